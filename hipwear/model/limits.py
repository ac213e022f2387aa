"""The bounds every entry point of the model checks, declared once (the FMU, the CLI and the sweeps read them here)."""

#: A step ends a cycle if it reaches within this fraction of cycle_period of the cycle end.
CYCLE_END_TOLERANCE = 1e-9

#: Node-steps from which backend "auto" takes numba: about a second of numpy work (30-40 ns per
#: node-step), against numba's import and cache load (about 0.5 s; 1.5 s to compile the first time
#: on a machine). Below it, and where the amount of work is unknown (the FMU), numpy runs.
NUMBA_WORTH = 3e7

#: Largest load magnitude a step accepts [N]. The highest hip contact forces measured in vivo are
#: about 8.7 body weights, when stumbling (Bergmann et al. 2004, Langenbecks Arch Surg 389:53-59):
#: 12.8 kN for a 150 kg patient. 20 kN is above any hip; larger loads are input errors.
MAX_LOAD = 20e3
#: Largest angular-velocity magnitude a step accepts [rad/s]. The shipped cycles peak at 2.5 rad/s
#: (ISO 14242-1, ProSim) and 3.0 rad/s (OpenSim walk); 50 rad/s (2900 deg/s), twenty times more,
#: is no hip motion: larger values are input errors (deg/s given for rad/s, say).
MAX_OMEGA = 50.0
#: Largest number of real cycles a run or one simulated cycle may stand for: 1e10 cycles are about
#: 10 000 years of walking at 1e6 cycles a year; more has no physical meaning (the cup wears
#: through long before).
MAX_CYCLES = 1e10
#: Largest amount of work one step of the accumulator (one FMI step) may cost, in node-steps: the
#: mesh's nodes times the sub-steps the step is cut into at cycle ends (plus a worn-surface
#: solve's worst case, 61 passes over the nodes). About half a second in the FMU's native runtime
#: (about 10 ns a node-step) and two in numpy (about 40 ns): no legal call runs much longer.
MAX_STEP_NODE_STEPS = 5e7
#: Newton iterations of the worn-surface contact solve, at most (hipwear.model.contact.worn).
FIELD_SOLVE_ITERATIONS = 60
