"""Benchmark: soft-string torque and drag of a 5000 m well at 1 m elements, and the
minimum-curvature trajectory of a 5000-station survey, each beside the field library
that does the same (welleng, wellpathpy), measured in one run.

The well: a build-and-hold (kick-off 500 m, 3 deg/30 m to 60 deg, azimuth 30 deg,
5000 m MD); 13 3/8 in casing to 1500 m (mu 0.2), 8 1/2 in open hole (mu 0.3); 4650 m
of 5 in 19.5 lb/ft drill pipe, 150 m of 5 in heavy-weight and 200 m of 6 1/2 in
collars; 10 ppg mud. welleng gets the same trajectory as stations every 1 m (its
elements are the survey intervals) and every 30 m (a field survey's spacing), as
published and with its two discrepancies corrected (docs/wells.md, W2). Times
are the median of ``--repeat`` calls (after one warm-up call, which is shown apart);
the ratio is welleng's time over ours.

Run::

    PYTHONPATH=. python3 benchmarks/torque_drag.py [--repeat 7]
"""

import argparse
import statistics
import time
import warnings

import numpy as np

IN = 0.0254


def well():
    from bondgraph_components.drillstring.layout import Mud, StringLayout
    from bondgraph_components.drillstring.section import PipeSection
    from bondgraph_components.wells import HoleSection, build_and_hold
    tr = build_and_hold(5000.0, 500.0, 3.0, 60.0, 30.0)
    secs = (PipeSection(L=4650.0, OD=5 * IN, ID=4.276 * IN, cross_section="tube", name="dp"),
            PipeSection(L=150.0, OD=5 * IN, ID=3.0 * IN, cross_section="tube", name="hwdp"),
            PipeSection(L=200.0, OD=6.5 * IN, ID=2.8125 * IN, cross_section="tube",
                        name="collars"))
    string = StringLayout(secs, mud=Mud(density=1198.0))
    hole = [HoleSection("13 3/8 in casing", 1500.0, 12.415 * IN, 0.2, cased=True),
            HoleSection("8 1/2 in open hole", 5000.0, 8.5 * IN, 0.3)]
    return tr, string, hole


def timed(fn, repeat):
    t0 = time.perf_counter()
    out = fn()
    first = time.perf_counter() - t0
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return out, first, statistics.median(times)


def welleng_case(tr, string, hole, step, wob, tob, corrected=False):
    from welleng.architecture import BHA, WellBore
    from welleng.survey import Survey
    from welleng.torque_drag import TorqueDrag

    class Corrected(TorqueDrag):
        """Delta I going up the element, and the radii in the elements' order."""
        def get_inc_delta(self):
            super().get_inc_delta()
            self.inc_delta = -self.inc_delta

        def get_weight_buoyed_and_radius(self):
            super().get_weight_buoyed_and_radius()
            self.radius = self.radius[::-1]
    model = Corrected if corrected else TorqueDrag
    L = string.L
    md = np.union1d(np.arange(0.0, L, step), [h.bottom_md for h in hole]
                    + list(string.depths[1:]))
    q = tr.at(md)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        survey = Survey(md=md, inc=np.degrees(q.inclination), azi=np.degrees(q.azimuth))
    wb = WellBore("wb", 0, L, method="top_down")
    for h in hole:
        wb.add_section(id=h.diameter, bottom=h.bottom_md, coeff_friction_sliding=h.friction,
                       name=h.name)
    bha = BHA("string", 0, L)
    for k, sec in reversed(list(enumerate(string.sections))):
        extra = {} if k == 0 else {"length": sec.L}
        bha.add_section(od=sec.OD, unit_weight=sec.mu * sec.g, density=sec.rho / 1000,
                        name=sec.name, **extra)

    def run():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return model(survey, wb, bha, fluid_density=string.mud.density / 1000,
                         wob=wob, tob=tob)
    return run


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args(argv)
    from bondgraph_components.wells import Trajectory
    from bondgraph_components.wells.torque_drag import torque_and_drag
    tr, string, hole = well()
    wob, tob = 100e3, 10e3

    print("Soft-string torque and drag, 5000 m MD, 1 m elements (median of "
          f"{args.repeat}; first call in brackets)")
    ours, total = {}, 0.0
    ops = [("trip_out", {}), ("trip_in", {}), ("rotate_off_bottom", {}),
           ("rotate_on_bottom", dict(wob=wob, bit_torque=tob))]
    print(f"  {'operation':20s} {'ours [ms]':>14s} {'hook load [kN]':>15s} "
          f"{'torque [kN m]':>14s} {'elements':>9s}")
    for op, kw in ops:
        res, first, med = timed(lambda: torque_and_drag(tr, string, hole, op, **kw),
                                args.repeat)
        ours[op] = res
        total += med
        print(f"  {op:20s} {med * 1e3:7.2f} ({first * 1e3:5.1f}) {res.hook_load / 1e3:15.2f} "
              f"{res.surface_torque / 1e3:14.3f} {len(res.md_mid):9d}")
    print(f"  all four: {total * 1e3:.1f} ms (target <= 50 ms for one)")

    print("\nwelleng 0.30 TorqueDrag on the same well (one call computes pick-up, "
          "slack-off, rotating and drilling)")
    for step, corrected in ((1.0, False), (30.0, False), (1.0, True)):
        run = welleng_case(tr, string, hole, step, wob, tob, corrected)
        td, first, med = timed(run, max(1, args.repeat // 2))
        ratio = med / total
        print(f"  stations every {step:4.0f} m{', corrected' if corrected else ''}: "
              f"{med * 1e3:8.1f} ms ({first * 1e3:6.1f}); welleng / ours (all four) = "
              f"{ratio:6.1f}")
        for name, op, attr in (("pickup", "trip_out", "tension"),
                               ("slackoff", "trip_in", "tension"),
                               ("rotating", "rotate_off_bottom", "tension"),
                               ("drilling", "rotate_on_bottom", "tension")):
            theirs = getattr(td, attr)[name][0]
            print(f"    {name:9s} hook load {theirs / 1e3:10.2f} kN, ours "
                  f"{ours[op].hook_load / 1e3:10.2f} kN ({theirs / ours[op].hook_load - 1:+.2e})")
        for name, op in (("rotating", "rotate_off_bottom"), ("drilling", "rotate_on_bottom")):
            theirs = td.torque[name][0]
            print(f"    {name:9s} torque    {theirs / 1e3:10.3f} kN m, ours "
                  f"{ours[op].surface_torque / 1e3:8.3f} kN m "
                  f"({theirs / ours[op].surface_torque - 1:+.2e})")
    print("  (as published, welleng adds the tension's pull and the weight in a build, "
          "where they\n   oppose, and pairs the collar elements with the pipe's radius; "
          "'corrected' reverses\n   both: docs/wells.md, note W2)")

    print("\nMinimum curvature, 5000 stations (random 3-D survey), median of "
          f"{args.repeat}")
    import wellpathpy as wp
    rng = np.random.default_rng(1)
    md = np.linspace(0.0, 5000.0, 5000)
    inc = np.clip(np.cumsum(rng.normal(0, 0.5, md.size)), 0, 120)
    azi = np.cumsum(rng.normal(0, 1.0, md.size)) % 360
    traj, first, med = timed(lambda: Trajectory.from_survey(md, inc, azi), args.repeat)
    dev = wp.deviation(md=md, inc=inc, azi=azi)
    pos, wfirst, wmed = timed(dev.minimum_curvature, args.repeat)
    ref = np.column_stack([pos.northing, pos.easting, pos.depth])
    print(f"  ours (stations)     {med * 1e3:7.2f} ms ({first * 1e3:5.1f})")
    print(f"  wellpathpy          {wmed * 1e3:7.2f} ms ({wfirst * 1e3:5.1f});"
          f" wellpathpy / ours = {wmed / med:.2f}; max |position difference| = "
          f"{np.abs(traj.positions - ref).max():.1e} m")
    q = np.linspace(0.0, 5000.0, 5001)
    _, first, med = timed(lambda: traj.at(q), args.repeat)
    print(f"  ours at(5001 MDs)   {med * 1e3:7.2f} ms ({first * 1e3:5.1f}; first call builds "
          f"the station frames)")


if __name__ == "__main__":
    main()
