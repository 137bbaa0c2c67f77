"""A dispersion fault map with the ema_phm package (notebook-style: run it whole, or cell by
cell in an editor that knows `# %%`).

The paper's three fault maps (friction x coil short; C of the reference current under the
sine, of the user position under the open-loop step, of the user velocity under the ramp),
first nominal, then for a Monte Carlo of EMAs whose physical parameters are dispersed by
+-5 % around their reference values (a campaign on dask: an embedded LocalCluster, one worker
per core). The figure shows each nominal curve and the band the dispersed units span around it,
against the identification's band (5 % of the map's range, `ema_phm.identify`).

    .venv/bin/python examples/dispersion_map.py [--samples 8] [--out dispersion_map.png]
"""

# %% set-up
import argparse
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ema_phm  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dist", default=os.environ.get("EMA_DIST", "dist"), help="folder of ema.fmu and ema_monitor.fmu")
    ap.add_argument("--samples", type=int, default=8, help="dispersed EMAs (Monte Carlo samples)")
    ap.add_argument("--dispersion", type=float, default=0.05, help="+- fraction of every physical parameter")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    ap.add_argument("--table", default=None, help="Parquet table of the campaign (reused: a rerun skips its runs)")
    ap.add_argument("--out", default="dispersion_map.png")
    a = ap.parse_args()
    ema, monitor = Path(a.dist) / "ema.fmu", Path(a.dist) / "ema_monitor.fmu"

    # %% the nominal maps: the CLI's `ema-phm maps`, by the same library call
    nominal = ema_phm.default_maps(ema=ema, monitor=monitor)
    g1, g2 = nominal[0].g1_levels, nominal[0].g2_levels

    # %% the dispersion campaign on dask: the same grid and commands, `samples` dispersed EMAs
    print(f"dispersed physical parameters (+-{100 * a.dispersion:g} %): {', '.join(ema_phm.dispersion_parameters())}")
    table = ema_phm.campaign(a.table, ema=ema, monitor=monitor, faults={"friction_factor": g1, "coil_short": g2},
                             dispersion=a.dispersion, samples=a.samples, seed=a.seed, n_workers=a.workers)
    print(f"{len(table)} runs ({table.attrs['executed']} made now)")
    per_unit = [ema_phm.maps_from_table(table, sample=s) for s in range(a.samples)]

    # %% the figure: nominal curves, the dispersed units' band, the identification's band
    fig, axes = plt.subplots(1, 3, figsize=(16, 5), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(g2)))
    for k, (ax, nom) in enumerate(zip(axes, nominal)):
        units = np.stack([maps[k].values for maps in per_unit])  # (unit, coil level, friction level)
        lo, hi = units.min(axis=0), units.max(axis=0)
        delta = ema_phm.identify([nom], [float(nom.values[0, 0])])["stages"][0]["dispersion"]
        for j, c in enumerate(colours):
            ax.fill_between(g1, lo[j], hi[j], color=c, alpha=0.25, linewidth=0)
            ax.plot(g1, nom.values[j], color=c, marker="o", ms=3, label=f"coil short {g2[j]:.2f}")
        ax.errorbar([g1[-1] * 1.03], [nom.values[0, -1]], yerr=[[delta], [delta]], color="k", capsize=4,
                    label="identification band (5 % of the range)")
        spread = (hi - lo).max()
        ax.set_title(f"{nom.parameter}\nunits span up to {spread:.3g}, band +-{delta:.3g}")
        ax.set_xlabel("friction factor [x nominal]")
        ax.set_ylabel("C")
        ax.grid(alpha=0.3)
        print(f"{nom.parameter}: the +-{100 * a.dispersion:g} % units span up to {spread:.4g} in C "
              f"({spread / (2 * delta):.2f} x the identification band of +-{delta:.4g})")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Fault maps, nominal (lines) and {a.samples} EMAs with +-{100 * a.dispersion:g} % physical "
                 f"parameters (bands)")
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":  # dask's worker processes import this file again: the guard keeps them out
    main()
