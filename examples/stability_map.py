"""The stability map of the paper's drillstring: 33 x 20 runs from rest over (Omega, Wob0),
classified, with the linear (Hopf) boundary of steady slip and the paper's cases over it.

    python examples/stability_map.py [--jobs 2] [--out docs/img/stability_map.png]

This is what ``hybridrill sweep examples/navarro2004.toml --grid Omega=4:20:33
--grid Wob0=0.1:2:20 --out map.csv --plot map.png`` does, plus the paper's cases marked.
The results are kept in ``map.csv`` next to the picture, and a rerun resumes from them.
"""

import argparse
import pathlib

from hybridrill import load_model
from hybridrill.plotting import stability_map
from hybridrill.sweep import Sweep, parse_grid

HERE = pathlib.Path(__file__).resolve().parent
PAPER_CASES = [(17.0, 1.0, "3.1"), (16.0, 1.0, "3.2"), (16.0, 0.1472, "3.4")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", default=str(HERE.parent / "docs" / "img" / "stability_map.png"))
    args = parser.parse_args()
    path = HERE / "navarro2004.toml"
    results = pathlib.Path(args.out).with_suffix(".csv")
    sweep = Sweep(
        str(path), [parse_grid("Omega=4:20:33"), parse_grid("Wob0=0.1:2:20")], str(results)
    )
    ran, total = sweep.run(jobs=args.jobs)
    print(f"{results}: {total} points ({ran} run now)")
    stability_map(
        results,
        args.out,
        model=load_model(path),
        marks=PAPER_CASES,
        title="navarro2004: 660 runs from rest, 100 s, classified over 50-100 s",
        metric="stick_fraction",
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
