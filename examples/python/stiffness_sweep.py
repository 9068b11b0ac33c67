"""Joint stiffness sweep: how the fitted spine and the apical ribs answer to one factor on
every joint's stiffness, for the bundled example cases, as a matplotlib figure and a CSV.

    PYTHONPATH=build/python python3 examples/python/stiffness_sweep.py --out out/sweep
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only: no window
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

import torsomorph  # noqa: E402

EXAMPLES = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, required=True, help="folder for sweep.csv and sweep.png")
    ap.add_argument("--resolution", default="default", choices=["coarse", "default", "fine"])
    ap.add_argument("--scales", type=float, nargs="+", default=[0.25, 0.5, 1.0, 2.0, 4.0])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()

    cases = [EXAMPLES / "rt_ll.json", EXAMPLES / "thoracic_partial.json"]
    rows = pd.DataFrame(torsomorph.sweep(cases, {"joints.stiffness_scale": args.scales}, resolution=args.resolution, jobs=args.jobs))
    args.out.mkdir(parents=True, exist_ok=True)
    rows.to_csv(args.out / "sweep.csv", index=False)

    fig, (cobb, ribs) = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    for case, r in rows.groupby("case"):
        r = r.sort_values("joints.stiffness_scale")
        cobb.plot(r["joints.stiffness_scale"], r["error_MT_Cobb_deg"], marker="o", label=case)
        ribs.plot(r["joints.stiffness_scale"], r["rib_follow"], marker="o", label=case)
    for ax, label in ((cobb, "main thoracic Cobb, model - measured [deg]"), (ribs, "apical rib twist / vertebra twist")):
        ax.set_xscale("log", base=2)
        ax.set_xticks(args.scales, [f"{s:g}" for s in args.scales])
        ax.set_xlabel("joint stiffness factor")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    cobb.axhline(0.0, color="black", lw=0.8)
    cobb.legend(fontsize=7)
    fig.suptitle(f"Joint stiffness sweep ({args.resolution} template, soft tissue)")
    fig.savefig(args.out / "sweep.png", dpi=120)
    print(rows[["case", "joints.stiffness_scale", "converged", "MT_Cobb_deg", "error_MT_Cobb_deg", "rib_follow"]].to_string(index=False))
    print(f"figure: {args.out / 'sweep.png'}")


if __name__ == "__main__":
    main()
