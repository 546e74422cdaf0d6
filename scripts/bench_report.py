#!/usr/bin/python3
"""Writes the run-time-against-error report from bench/turn_error's CSV:
the markdown page, the plot of CPU time per pose against error (log-log, each
family's Pareto front) and the plot of the survey's Table 1 against this
project's times on the same grids.

Plots with matplotlib (Debian's python3-matplotlib): static SVG and PNG made
offline, log axes and step lines built in, no browser or npm at report time.

usage: bench_report.py CSV TABLE1.csv OUT_DIR --command C --commit C --date D
                       --load L --seconds S --mode M
"""
import argparse
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.fonttype"] = "none"  # text stays text: smaller, searchable
import matplotlib.pyplot as plt  # noqa: E402

FAMILIES = [
    ("geometric", "#1b9e77", "o"),
    ("mass-spring", "#d95f02", "s"),
    ("fem-shell", "#7570b3", "D"),
    ("served", "#e7298a", "^"),
    ("reference", "#666666", "x"),
]


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_table1(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def compared(rows):
    return [r for r in rows if r["flat"] != "1" and int(r["compared"]) > 0]


def pareto(points):
    """The points no other of the list beats on both time and error."""
    front, best = [], math.inf
    for t, e, label in sorted(points):
        if e < best:
            front.append((t, e, label))
            best = e
    return front


def plot_time_error(rows, path):
    fig, ax = plt.subplots(figsize=(10, 6.5), dpi=100)
    for family, colour, marker in FAMILIES:
        pts = [(max(float(r["cpu_median_us"]), 1e-3), max(float(r["rms_mm"]), 1e-4),
                f'{r["model"]} {r["configuration"]}')
               for r in compared(rows) if r["family"] == family]
        if not pts:
            continue
        ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=colour, marker=marker,
                   label=family, zorder=3)
        front = pareto(pts)
        if family != "reference" and len(front) > 1:
            ax.step([p[0] for p in front], [p[1] for p in front], where="post", c=colour,
                    alpha=0.6, zorder=2)
        for t, e, label in front:
            ax.annotate(label, (t, e), textcoords="offset points", xytext=(4, 3), fontsize=7,
                        color=colour)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU time per pose, median (µs, one core)")
    ax.set_ylabel("RMS distance from the reference (mm)")
    ax.set_title("Run time against error, every model on the same drags (lines: Pareto fronts)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower left")
    fig.tight_layout()
    fig.savefig(path)
    fig.savefig(path[:-4] + ".png")
    plt.close(fig)


def table1_pairs(rows, table1):
    """(model, grid, survey s, ours s) for each Table 1 entry measured here."""
    out = []
    for t in table1:
        grid = t["grid"]
        for r in rows:
            config = r["configuration"]
            same = (r["model"] == t["model"] and r["family"] != "reference" and
                    (config == grid or (grid == "none" and r["model"] == "peel2d")))
            if same:
                out.append((t["model"], grid, float(t["seconds_per_pose"]),
                            float(r["cpu_median_us"]) * 1e-6))
                break
    return out


def plot_table1(pairs, path):
    fig, ax = plt.subplots(figsize=(10, 4.5), dpi=100)
    labels = [f"{m}\n{g}" for m, g, _, _ in pairs]
    ratios = [s / max(o, 1e-12) for _, _, s, o in pairs]
    ax.bar(range(len(pairs)), ratios, color="#1b9e77")
    ax.set_yscale("log")
    ax.set_xticks(range(len(pairs)))
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_ylabel("survey's time / ours (×, log)")
    ax.set_title("The survey's Table 1 against this project, same model and grid")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    for i, r in enumerate(ratios):
        ax.annotate(f"{r:,.0f}×", (i, r), textcoords="offset points", xytext=(0, 3),
                    ha="center", fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    fig.savefig(path[:-4] + ".png")
    plt.close(fig)


def seconds(s):
    if s >= 1:
        return f"{s:.3g} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    return f"{s * 1e6:.3g} µs"


def best_within(rows, budget_us, families):
    """The least-error configuration whose median pose fits the budget."""
    fit = [r for r in compared(rows) if r["family"] in families and
           float(r["cpu_median_us"]) <= budget_us]
    return min(fit, key=lambda r: float(r["rms_mm"])) if fit else None


def main():
    p = argparse.ArgumentParser()
    p.add_argument("csv")
    p.add_argument("table1")
    p.add_argument("out")
    for k in ("command", "commit", "date", "load", "seconds", "mode", "cores"):
        p.add_argument("--" + k, required=True)
    a = p.parse_args()
    rows = read_rows(a.csv)
    unsettled, judged = rows[0]["reference_unsettled"], rows[0]["reference_judged"]
    res = os.path.join(a.out, "results")
    plot_time_error(rows, os.path.join(res, "run-time-against-error.svg"))
    pairs = table1_pairs(rows, read_table1(a.table1))
    plot_table1(pairs, os.path.join(res, "table1-ratios.svg"))

    w = []
    w.append("# Run time against error\n")
    w.append(f"Generated by `scripts/bench-report{'' if a.mode == 'full' else ' --' + a.mode}`"
             ": do not edit by hand. Measured on commit "
             f"`{a.commit}`, {a.date}, on {a.cores} cores, load average {a.load} at the start; "
             f"the run took {a.seconds} s.\n")
    w.append("Every model poses the same drags — the bottom corner low and lifted, the bottom "
             "corner pulled from mid-height, the top corner; each forward over the spine and "
             "back, warm-started pose to pose as a reader's drag is — on the default page "
             "(0.15 × 0.22 m, office80). The reference is fem-shell on the finest mesh of the "
             "run; its rows *refined* and *tolerance* are its own change under one more "
             "refinement and a tighter tolerance: what no model can be measured below. Where "
             "the refined reference is more than 2% of W (3 mm) from it, the two meshes snap "
             "between branches at different moments of the drag and the reference has not "
             "settled: those poses judge no model (the rows *every pose* keep them; "
             f"{unsettled} of {judged} poses here). The first poses of each drag lift the "
             "corner from rest and are not compared either. An "
             "error is the distance of a reference vertex from the same material point of "
             "the model's pose (each pose resampled onto the reference's grid, so grids of "
             "any size compare), RMS and largest over the poses on the reference's branch; "
             "*other branch* counts poses whose far corner is on the other side of the spine "
             "than the reference's (the late-turn flop), left out of the errors. CPU time is "
             "the posing thread's, per pose, median and 95th percentile over the drags. "
             "peel2d is flat and only timed. How the numbers are made: "
             "`bench/turn_error.cpp`. The plots are drawn by matplotlib (Debian's "
             "python3-matplotlib: static SVG made offline, log axes built in, nothing to "
             "run in a browser), from the CSV, by `scripts/bench_report.py`.\n")
    w.append("```sh\n" + a.command + "\n```\n")
    w.append("![CPU time per pose against RMS error, log-log, each family's Pareto front]"
             "(results/run-time-against-error.svg)\n")
    w.append("| family | model | configuration | poses | failed | other branch | CPU median | "
             "CPU p95 | RMS error | largest error | largest, % of W |")
    w.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        t50, t95 = float(r["cpu_median_us"]) * 1e-6, float(r["cpu_p95_us"]) * 1e-6
        if r["flat"] == "1":
            w.append(f'| {r["family"]} | {r["model"]} | {r["configuration"]} | {r["poses"]} | '
                     f'{r["failed"]} | n/a | {seconds(t50)} | {seconds(t95)} | n/a (flat) | n/a '
                     '| n/a |')
            continue
        if int(r["compared"]) == 0:  # every pose failed, or none the reference settled on
            w.append(f'| {r["family"]} | {r["model"]} | {r["configuration"]} | {r["poses"]} | '
                     f'{r["failed"]} | {r["other_branch"]} | {seconds(t50)} | {seconds(t95)} | '
                     'n/a (no pose compared) | n/a | n/a |')
            continue
        w.append(f'| {r["family"]} | {r["model"]} | {r["configuration"]} | {r["poses"]} | '
                 f'{r["failed"]} | {r["other_branch"]} | {seconds(t50)} | {seconds(t95)} | '
                 f'{float(r["rms_mm"]):.3g} mm | {float(r["max_mm"]):.3g} mm | '
                 f'{float(r["max_percent_w"]):.3g}% |')
    w.append("")
    w.append("## The survey's Table 1, side by side\n")
    w.append("The survey's seconds per posture (§6.1; Java on a 2.8 GHz Pentium 4, "
             "`bench/survey_table1.csv`) against this project's median CPU time per pose on "
             "the same model and grid from the table above (the physical models' default "
             "static solver; mass-spring grids over 26 are solved at 26 and resampled).\n")
    w.append("![The survey's time over ours, per model and grid](results/table1-ratios.svg)\n")
    w.append("| model | grid | survey | ours | survey / ours |")
    w.append("|---|---|---|---|---|")
    for m, g, s, o in pairs:
        w.append(f"| {m} | {g} | {seconds(s)} | {seconds(o)} | {s / max(o, 1e-12):,.0f}× |")
    w.append("")
    w.append("## Which model for which budget, from the numbers above\n")
    for label, budget, fams in (
            ("Live, 1,000 readers at 60 Hz on one core (16.7 µs a pose)", 1e6 / 60 / 1000,
             ("geometric",)),
            ("Live, one reader at 60 Hz on one core (16.7 ms a pose)", 1e6 / 60,
             ("geometric", "mass-spring", "fem-shell")),
            ("Served from the turn cache (the poses were precomputed)", math.inf, ("served",)),
            ("Offline precompute (any time a pose)", math.inf, ("mass-spring", "fem-shell"))):
        r = best_within(rows, budget, fams)
        if r:
            w.append(f'- {label}: **{r["model"]} {r["configuration"]}**, '
                     f'{seconds(float(r["cpu_median_us"]) * 1e-6)} a pose, '
                     f'{float(r["rms_mm"]):.3g} mm RMS from the reference.')
        else:
            w.append(f"- {label}: nothing measured fits.")
    w.append("")
    w.append("Raw numbers: [results/turn-error.csv](results/turn-error.csv).")
    with open(os.path.join(a.out, "run-time-against-error.md"), "w") as f:
        f.write("\n".join(w) + "\n")


if __name__ == "__main__":
    main()
