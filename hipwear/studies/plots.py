"""The paper's kinds of figures, as PNG (literature units, labelled): contact-centre trajectory on
the cup, pressure map at peak load, CS map, wear maps per law (own and common scale), bars of
h_max and V. Maps are drawn on the cup's x_c - y_c plane, looking down the pole into the cup."""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Sequence

import matplotlib.tri as mtri
import numpy as np
from numpy.typing import NDArray
from matplotlib.figure import Figure

from ..io.files import atomic_write
from ..model.step import node_cosines
from ..model.sums import weighted_sum


_TRIANGULATIONS: dict = {}


def _triangulation(mesh) -> mtri.Triangulation:
    """The Delaunay triangulation of the mesh's projection, made once per mesh and reused by every
    map drawn on it (it is most of a map's cost)."""
    key = (mesh.size, mesh.radius, mesh.coverage, mesh.frame.tobytes())
    if key not in _TRIANGULATIONS:
        xc, yc = mesh.projected()
        _TRIANGULATIONS.clear()
        _TRIANGULATIONS[key] = mtri.Triangulation(1e3 * xc, 1e3 * yc)
    return _TRIANGULATIONS[key]


_PELVIS = {0: ("anterior", "posterior"), 2: ("superior", "inferior")}


def _direction(v, mesh) -> str:
    """The pelvis direction a cup-frame axis points most towards (y is lateral for a left hip, +y
    being the subject's left)."""
    k = int(np.argmax(np.abs(v)))
    pos = v[k] > 0
    if k == 1:
        left_hip = mesh.frame[1, 2] < 0   # the pole leans medially: towards -y for a left hip
        lateral = pos if left_hip else not pos
        return "lateral" if lateral else "medial"
    return _PELVIS[k][0 if pos else 1]


def _rim(ax, mesh) -> None:
    a = np.linspace(0, 2 * np.pi, 361)
    r = 1e3 * mesh.radius * np.sin(mesh.coverage)
    ax.plot(r * np.cos(a), r * np.sin(a), "k-", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x_c [mm] ({_direction(mesh.frame[:, 0], mesh)} \u2192)")
    ax.set_ylabel(f"y_c [mm] ({_direction(mesh.frame[:, 1], mesh)} \u2192)")


def _levels(lo: float, hi: float):
    """Round colour levels between lo and hi (ticks like 0.02, 0.04, not 0.01361)."""
    from matplotlib.ticker import MaxNLocator
    if not np.isfinite(hi) or hi <= lo:
        hi = lo + (abs(lo) or 1.0) * 1e-6
    lv = np.asarray(MaxNLocator(nbins=12).tick_values(lo, hi), dtype=float)
    return lv[(lv >= lo - 1e-12 * abs(hi - lo)) | (lv == lv[0])]


def _map(ax, tri, values, title, label, vmin=None, vmax=None, cmap="viridis", colorbar=True):
    """A map on the cup; returns the artist (for one colour bar shared by several maps)."""
    v = np.where(np.isfinite(values), values, np.nan)
    mask = np.any(~np.isfinite(v[tri.triangles]), axis=1)
    t = mtri.Triangulation(tri.x, tri.y, tri.triangles, mask=mask)
    lo = np.nanmin(v) if vmin is None else vmin
    hi = np.nanmax(v) if vmax is None else vmax
    levels = _levels(float(lo), float(hi))
    cs = ax.tricontourf(t, np.nan_to_num(v, nan=lo), levels=levels, cmap=cmap, extend="neither")
    if colorbar:
        ax.figure.colorbar(cs, ax=ax, label=label, shrink=0.8)
    ax.set_title(title, fontsize=9)
    return cs


def contact_figure(mesh, cycle, path: str | Path, contact_model=None, title: str = "") -> Path:
    """Contact-centre trajectory, pressure map at peak load, and CS map."""
    tri = _triangulation(mesh)
    fig, axes = new_figure(1, 3, figsize=(15, 4.6))
    ax = axes[0]
    c = cycle.trace_contact_centre
    local = c @ mesh.frame
    ok = np.isfinite(local[:, 0])
    sc = ax.scatter(1e3 * local[ok, 0], 1e3 * local[ok, 1], c=cycle.trace_time[ok], s=10, cmap="plasma")
    ax.figure.colorbar(sc, ax=ax, label="time [s]", shrink=0.8)
    _rim(ax, mesh)
    ax.set_title("contact-centre trajectory", fontsize=9)
    k = int(np.argmax(cycle.trace_load))
    if contact_model is not None and cycle.trace_load[k] > 0:
        u = cycle.trace_contact_centre[k] / mesh.radius
        p = contact_model.pressure(node_cosines(mesh.normal, u), contact_model.patch(float(cycle.trace_load[k])))
        _map(axes[1], tri, p / 1e6, f"pressure at peak load {cycle.trace_load[k]:.0f} N", "p [MPa]", vmin=0.0)
    else:
        _map(axes[1], tri, cycle.pressure_mean / 1e6, "cycle-mean pressure", "p_mean [MPa]", vmin=0.0)
    _rim(axes[1], mesh)
    _map(axes[2], tri, cycle.cross_shear, "cross-shear CS (blank: never in contact)", "CS [-]", vmin=0.0, vmax=0.5,
         cmap="magma")
    _rim(axes[2], mesh)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def wear_maps_figure(mesh, depth_mm: dict[str, np.ndarray], path: str | Path, common_scale: bool,
                     unit_label: str = "h [mm/Mc]", title: str = "") -> Path:
    """One wear map per law, each on its own scale or all on a common scale."""
    tri = _triangulation(mesh)
    n = len(depth_mm)
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = new_figure(rows, cols, figsize=(5 * cols, 4.3 * rows), squeeze=False)
    vmax = max(float(np.max(v)) for v in depth_mm.values()) if common_scale else None
    cs = None
    for ax, (law, d) in zip(axes.flat, depth_mm.items()):
        cs = _map(ax, tri, d, law, unit_label, vmin=0.0, vmax=vmax, cmap="inferno", colorbar=not common_scale)
        _rim(ax, mesh)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle((title + " - " if title else "") + ("common scale" if common_scale else "own scale per law"),
                 fontsize=10)
    fig.tight_layout()
    if common_scale and cs is not None:   # one colour bar for the one scale
        fig.colorbar(cs, ax=list(axes.flat), label=unit_label, shrink=0.8)
    return save_figure(fig, path)


def bars_figure(labels: Sequence[str], hmax_mm: Sequence[float], vol_mm3: Sequence[float], path: str | Path,
                title: str = "", per: str = "Mc", cases: Sequence[str] | None = None,
                reference_lines: Sequence[tuple[float, str]] = ()) -> Path:
    """Bars of h_max [mm/per] and V [mm^3/per] per law; with `cases` (one per value, in the same
    order as labels), grouped: a group per law, a coloured bar per case, one legend. Reference
    lines (value [mm/per], label) are drawn on the h_max panel (e.g. clinical rates)."""
    laws = list(dict.fromkeys(labels))
    groups = list(dict.fromkeys(cases)) if cases is not None else [""]
    fig, axes = new_figure(1, 2, figsize=(max(8, 0.9 * len(laws) * max(1, len(groups) / 2) + 5), 4.8))
    x = np.arange(len(laws))
    w = 0.8 / len(groups)
    for ax, vals, lab in ((axes[0], hmax_mm, f"h_max [mm/{per}]"), (axes[1], vol_mm3, f"V [mm^3/{per}]")):
        for g, case in enumerate(groups):
            ys = [v for v, lw, c in zip(vals, labels, cases or [""] * len(labels)) if c == case]
            xs = [laws.index(lw) for lw, c in zip(labels, cases or [""] * len(labels)) if c == case]
            ax.bar(np.array(xs) + (g - (len(groups) - 1) / 2) * w, ys, w, label=case or None)
        ax.set_xticks(x, [law.replace("_", " ") for law in laws], rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(lab)
        ax.grid(axis="y", alpha=0.3)
    for k, (value, text) in enumerate(reference_lines):
        axes[0].axhline(value, color=f"C{(k + 3) % 10}", ls="--", lw=1.0, label=text)
    if cases is not None or reference_lines:
        axes[0].legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def percent_difference_figure(reference: str, others: Sequence[str], laws: Sequence[str],
                              h_pct: Sequence[Sequence[float]], v_pct: Sequence[Sequence[float]], path: str | Path,
                              title: str = "") -> Path:
    """The paper's percentage-difference panels: per law, h_max and V of each case against the
    reference case, 100 (x / x_ref - 1) [%]. h_pct[i][j]: case i, law j."""
    fig, axes = new_figure(1, 2, figsize=(max(8, 1.1 * len(laws) + 5), 4.6))
    x = np.arange(len(laws))
    w = 0.8 / max(1, len(others))
    for ax, vals, lab in ((axes[0], h_pct, "h_max"), (axes[1], v_pct, "V")):
        for i, case in enumerate(others):
            ax.bar(x + (i - (len(others) - 1) / 2) * w, vals[i], w, label=case)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xticks(x, laws, rotation=35, ha="right", fontsize=8)
        ax.set_ylabel(f"{lab} against '{reference}' [%]")
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def kc_pressure_figure(cs_values: Sequence[float], pressures_mpa: NDArray, kc_of: Callable, liu_kc: Callable,
                       kf_fits: dict[str, Callable], path: str | Path) -> Path:
    """The paper's Fig. 15: (a) k_c = k_f(CS, p) p against the pressure for several CS, beside Liu's
    k_c(CS) (fitted at 3.18 MPa); (b) the two fits of Kang 2008's k_f(CS) data. Literature units."""
    fig, (a, b) = new_figure(1, 2, figsize=(11, 4.4))
    for cs in cs_values:
        line = a.plot(pressures_mpa, [kc_of(cs, p) for p in pressures_mpa], label=f"k_f(CS, p) p, CS = {cs:g}")
        a.axhline(liu_kc(cs), ls="--", color=line[0].get_color(), lw=1)
    a.axvline(3.18, color="gray", lw=0.8, ls=":")
    a.set_xlabel("contact pressure p [MPa]")
    a.set_ylabel("k_c [-]  (dashed: Liu's k_c(CS), fitted at 3.18 MPa)")
    a.set_title("(a) k_c = k_f(CS, p) p (Kang 2009) against p", fontsize=9)
    a.legend(fontsize=7)
    a.grid(alpha=0.3)
    cs_axis = np.linspace(0.01, 0.5, 200)
    for name, f in kf_fits.items():
        b.plot(cs_axis, [f(c) for c in cs_axis], label=name)
    b.set_xlabel("cross-shear CS [-]")
    b.set_ylabel("k_f [mm^3/(N m)]")
    b.set_title("(b) two fits of Kang 2008's k_f(CS) data", fontsize=9)
    b.legend(fontsize=7)
    b.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def new_figure(nrows: int = 1, ncols: int = 1, figsize: tuple[float, float] = (6.4, 4.8), squeeze: bool = True):
    """A figure and its axes, without pyplot: no backend is chosen or switched (the user's stays),
    and nothing is kept in pyplot's global figure list."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, squeeze=squeeze)


def save_figure(fig, path) -> Path:
    """Write the figure (format from the suffix, PNG by default) whole or not at all."""
    p = Path(path)
    with atomic_write(p) as tmp:
        fig.savefig(tmp, dpi=110, format=p.suffix.lstrip(".") or "png")
    return p


def _maps_mesh(maps_csv: str | Path, params):
    """The checked maps table and the mesh its nodes are on: the mesh of `params` if given (then
    the file's nodes must be on it), else of the parameters in the file's header."""
    from ..errors import MapsError
    from ..model.mesh import CupMesh
    from ..io.output import maps_parameters, read_maps_table
    from ..model.parameters import Parameters
    tab = read_maps_table(maps_csv)
    own = maps_parameters(tab)
    if params is None:
        if own is None:
            raise MapsError(f"{maps_csv}: no parameters line in its header: give the run's --config")
        params = Parameters.from_mapping(own)
    mesh = CupMesh.for_parameters(params)
    pos = np.column_stack([tab.columns[k] for k in ("x_m", "y_m", "z_m")])
    if pos.shape != mesh.positions.shape or not np.allclose(pos, mesh.positions, rtol=0, atol=1e-12):
        raise MapsError(f"{maps_csv}: its {len(pos)} nodes are not those of the mesh of the given parameters "
                        f"({mesh.size} nodes): give the --config of the run that wrote it, or none")
    return tab, mesh


def wear_maps_from_csv(maps_csv: str | Path, params, path: str | Path, per_mc: float = 1.0,
                       title: str = "") -> Path:
    """Wear maps PNG (own scale per law) from a maps CSV (`hipwear run --maps` or the FMU's
    result_file), on the mesh of `params` (None: of the file's own parameters). `per_mc` turns the
    file's depths into per-Mc values: depth [m] * 1e3 * per_mc [mm/Mc]."""
    tab, mesh = _maps_mesh(maps_csv, params)
    depth = {k[len("wear_depth_m_"):]: 1e3 * per_mc * v for k,
             v in tab.columns.items() if k.startswith("wear_depth_m_")}
    return wear_maps_figure(mesh, depth, path, common_scale=False, unit_label="h [mm/Mc]", title=title)


def figures_from_maps(maps_csv: str | Path, params, outdir: str | Path, per_mc: float = 1.0,
                      title: str = "") -> list[Path]:
    """The map figures from a maps CSV (`hipwear run --maps` or HipWear.fmu's result_file): wear maps
    on own and common scale, CS and mean-pressure maps, bars of h_max and V, on the mesh of `params`
    (None: of the file's own parameters). `per_mc` turns the file's depths into per-Mc values
    (1e6 / cycles the file stands for)."""
    tab, mesh = _maps_mesh(maps_csv, params)
    out = Path(outdir)
    depth = {k[len("wear_depth_m_"):]: 1e3 * per_mc * v for k,
             v in tab.columns.items() if k.startswith("wear_depth_m_")}
    paths = [wear_maps_figure(mesh, depth, out / "wear_own.png", False, title=title),
             wear_maps_figure(mesh, depth, out / "wear_common.png", True, title=title)]
    tri = _triangulation(mesh)
    fig, axes = new_figure(1, 2, figsize=(10, 4.6))
    _map(axes[0], tri, tab.columns["pressure_mean_pa"] / 1e6, "cycle-mean pressure", "p_mean [MPa]", vmin=0.0)
    _map(axes[1], tri, tab.columns["cross_shear"], "cross-shear CS (blank: never in contact)", "CS [-]",
         vmin=0.0, vmax=0.5, cmap="magma")
    for ax in axes:
        _rim(ax, mesh)
    fig.tight_layout()
    paths.append(save_figure(fig, out / "cs_pressure.png"))
    area = tab.columns["area_m2"]
    laws = list(depth)
    paths.append(bars_figure(laws, [float(depth[x].max()) for x in laws],
                             [1e9 * weighted_sum(depth[x] / 1e3, area) for x in laws], out / "bars.png", title=title))
    return paths
