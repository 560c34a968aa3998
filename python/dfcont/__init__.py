"""dfcont: describing-function and harmonic-balance analysis of nonlinear rail-vehicle dynamics.

    import dfcont
    case = dfcont.Case("cases/wheelset_deadband.ini", set={"V": 120})
    locus = case.hunting()
    print(locus.results["nonlinear_critical_speed"], locus.result_units["nonlinear_critical_speed"])
    speeds, amplitudes = locus.columns["V"], locus.columns["amplitude"]

Every analysis returns a Record whose columns, results, branches and special points have the
names of the CLI's branch.csv and summary.json. Bad input raises dfcont.Error with the CLI's message.
"""
from ._dfcont import Case, Record, Error, __version__, build_commit, geometry

__all__ = ["Case", "Record", "Error", "__version__", "build_commit", "geometry"]
