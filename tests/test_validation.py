"""Issue 14 point 7: docs/validation.md is regenerated from the code, so it cannot rot."""
from hipwear.studies import validation


def test_the_validation_page_holds_exactly_what_the_code_computes():
    page = validation.page_path().read_text(encoding="utf-8")
    assert validation.page_table(page) == validation.table()


def test_the_nominal_pressure_reading_is_closer_to_the_papers_k_f_cs_p_wear():
    rows = {r.quantity: r for r in validation.rows()}
    for case, paper in (("in vivo", 0.066), ("ProSim", 0.055)):
        node = float(rows[f"h_max [mm/Mc], k_f(CS, p) / Liu k_c(CS), {case}, p_mean at the node"].hipwear.split()[0])
        nominal = float(rows[f"h_max [mm/Mc], k_f(CS, p) / Liu k_c(CS), {case}, nominal p_mean = mean of L / A"]
                        .hipwear.split()[0])
        assert abs(nominal - paper) < abs(node - paper)


def test_the_clinical_table_of_the_page_holds_what_the_code_computes():
    page = validation.page_path().read_text(encoding="utf-8")
    assert validation.page_table(page, validation.BEYOND_BEGIN, validation.BEYOND_END) == validation.clinical_table()
