"""What a drilling run prints: its summary (:func:`~bondgraph_models.drilling.run.run`'s
``summary.json``) as lines a drilling engineer reads."""

from __future__ import annotations

__all__ = ["format_summary"]


def _format_torque_drag(td):
    ops = td["operations"]
    side = max(ops.values(), key=lambda r: r["max_side_force"])
    flagged = sum(len(b["intervals"]) for b in td["buckling"].values())
    return ["  torque and drag: hook load " + ", ".join(
                f"{op.replace('_', ' ')} {r['hook_load'] / 1e3:.0f} kN" for op, r in ops.items())
            + f"; surface torque on bottom {ops['rotate_on_bottom']['surface_torque'] / 1e3:.2f} "
            f"kN m; max side force {side['max_side_force']:.0f} N/m at "
            f"{side['max_side_force_md']:.0f} m MD; buckling "
            + (f"flagged in {flagged} interval(s)" if flagged else "none flagged")
            + f" ({td['out_dir']}/)"]


def format_summary(s):
    from bondgraph_components.drillstring.equilibrium import describe_supports
    eq, bs, f = s["equilibrium"], s["bit_speed"], s["frequencies"]
    sections = s["options"]["sections"]
    if not isinstance(sections, str):
        sections = ", ".join(f"{d['name']} {d['length']:.0f} m" for d in s["layout"])
    lines = [
        f"Drilling ({s['options']['bit']} bit, {s['options']['rpm']:g} rpm, "
        f"WOB {eq['wob'] / 1e3:.1f} kN, sections {sections})"
        + (f", well '{s['well']['name']}' ({s['well']['file']})" if s.get("well") else "")
        + ":",
        f"  hook load {eq['hook_load'] / 1e3:.1f} kN of {eq['buoyed_weight'] / 1e3:.1f} kN "
        f"buoyed weight{' along the path' if 'vertical_buoyed_weight' in eq else ''}; "
        f"neutral point at z = {eq['neutral_point']:.1f} m "
        f"({eq['neutral_section']})",
        f"  critical bit load {eq['critical_bit_load'] / 1e3:.1f} kN (stepped string, "
        f"{describe_supports(eq['supports'], sum(d['length'] for d in s['layout']))})",
        "  natural frequencies [rad/s]: " + "; ".join(
            f"{k} {', '.join(f'{v:.3g}' for v in vals[:3]) or 'none'}"
            for k, vals in f.items()),
        f"  top drive: {s['controller']['name']} controller ("
        + ", ".join(f"{k} {v:.4g}" for k, v in s["controller"]["gains"].items()) + ")",
        f"  bit speed mean {bs['mean']:.3f} rad/s, min {bs['min']:.3f}, max {bs['max']:.3f}; "
        f"stick-slip severity {bs['stick_slip_severity']:.3f}, stuck "
        f"{100 * bs['stick_time_fraction']:.1f} % of the time"
        + (f", period {bs['dominant_period']:.2f} s" if bs["dominant_period"] else "")
        + _format_breakaway(bs),
        "  whirl rate of the bit: "
        + ("none (no lateral motion)" if s["whirl_rate"] is None
           else f"{s['whirl_rate']:.3f} rad/s (orbit radius {s['whirl']['orbit_radius']:.2e} m)"),
        _format_drilling(s["drilling"]),
        *([f"  along the hole: wall friction torque {s['along_hole']['friction_torque'] / 1e3:.2f} "
           f"kN m, axial drag {s['along_hole']['axial_drag'] / 1e3:.2f} kN; side force "
           f"{eq['side_force_total'] / 1e3:.0f} kN, hook load {eq['hook_load'] / 1e3:.1f} kN of "
           f"{eq['vertical_buoyed_weight'] / 1e3:.1f} kN vertical buoyed weight"]
          if "along_hole" in s else []),
        *(_format_torque_drag(s["torque_drag"]) if "torque_drag" in s else []),
        *(_format_sequence(s["sequence"]) if "sequence" in s else ()),
        f"  {s['run']['states']} states, t_rt = {s['run']['t_rt']:.3g} "
        f"({s['run']['backend']}), build {s['run']['build_time']:.2f} s",
        f"  summary.json, {s.get('timeseries_file', 'timeseries.csv')} and figures in "
        f"{s['out_dir']}/"
        + ("" if s["figures"]["orbit.png"].startswith("the bit") else
           f" (orbit.png {s['figures']['orbit.png']})")]
    return "\n".join(lines)


def _format_breakaway(bs):
    if "breakaway_time" not in bs:
        return ""
    if bs["breakaway_time"] is None:
        return "; the bit never broke free"
    return (f"; the bit broke free at t = {bs['breakaway_time']:.1f} s"
            + (f"; {bs['verdict']}" if "verdict" in bs else ""))


def _format_sequence(q):
    e, off = q["events"], q["off_bottom"]
    lines = []
    if off is not None:
        lines.append(f"  off bottom to t = {off['window'][1]:.2f} s: top drive "
                     f"{off['surface_speed']:.1f} rpm, torque {off['surface_torque']:.3f} kN m"
                     + (f"; tagged bottom at {e['tagged_at']:.2f} s" if e["tagged_at"]
                        is not None else "; never tagged bottom")
                     + (f" at {e['tag_speed']:.3f} m/s" if e["tag_speed"] is not None else ""))
    if e["never_broke_free"]:
        lines.append(f"  start-up: the bit stalled at {e['stalled_at']:.2f} s and never "
                     f"broke free ({e['stuck_until_end']:.1f} s stuck to the end)")
    elif e["stalled_at"] is not None:
        lines.append(f"  start-up: the bit stalled at {e['stalled_at']:.2f} s, broke free "
                     f"at {e['broke_free_at']:.2f} s (stuck {e['stuck_time']:.2f} s)")
    elif e["first_wob_at"] is not None:
        lines.append("  start-up: the bit kept turning under weight (no stall)")
    lines.append(f"  sequence: {len(q['phases'])} phases; at the end: {q['verdict']}")
    return lines


def _format_drilling(d):
    mse = f"MSE {d['mse']:.1f} MPa" if d["mse"] is not None else f"no MSE ({d['note']})"
    return (f"  over t = {d['window'][0]:g} .. {d['window'][1]:g} s: bit {d['bit_speed']:.1f} "
            f"rpm, top drive {d['surface_speed']:.1f} rpm, torque on bit "
            f"{d['torque_on_bit']:.2f} kN m, top drive {d['surface_torque']:.2f} kN m, "
            f"WOB {d['wob']:.1f} kN; ROP {d['rop']:.1f} m/h, {mse}")
