"""Soft tissue ablation on virtual patients: a cohort of phantoms (each with its ground
truth), fitted with and without soft tissue, and the mean absolute error per metric and
variant as a pandas table (printed, and written as CSV).

    PYTHONPATH=build/python python3 examples/python/ablation_table.py --count 5 --out out/ablation
"""

import argparse
import pathlib

import pandas as pd

import torsomorph

METRICS = ["MT_Cobb_deg", "TLL_Cobb_deg", "TK_deg", "LL_deg", "AVT_thorax_mm", "RVAD_8_deg", "RH_8_mm"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, required=True, help="folder for phantoms.csv, runs.csv and errors.csv")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--count", type=int, default=5)
    ap.add_argument("--phantom-resolution", default="fine", choices=["coarse", "default", "fine"], help="truth model's mesh")
    ap.add_argument("--resolution", default="default", choices=["coarse", "default", "fine"], help="the fit's template")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()

    phantoms = torsomorph.cohort(args.seed, args.count, jobs=args.jobs, resolution=args.phantom_resolution)
    runs = pd.DataFrame(torsomorph.ablation(phantoms, resolution=args.resolution, jobs=args.jobs))
    errors = runs.melt(id_vars=["case", "variant"], value_vars=["error_" + m for m in METRICS if "error_" + m in runs],
                       var_name="metric", value_name="error").dropna()
    errors["metric"] = errors["metric"].str.removeprefix("error_")
    table = errors.assign(abs_error=errors["error"].abs()).pivot_table(index="metric", columns="variant", values="abs_error",
                                                                     aggfunc="mean")
    args.out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(torsomorph.phantom_table(phantoms)).to_csv(args.out / "phantoms.csv", index=False)
    runs.to_csv(args.out / "runs.csv", index=False)
    table.to_csv(args.out / "errors.csv")
    print(f"{args.count} phantoms, {len(runs)} fits, {int((~runs['converged']).sum())} not converged")
    print("mean absolute error against the truth:")
    print(table.round(2).to_string())


if __name__ == "__main__":
    main()
