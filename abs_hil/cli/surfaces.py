"""`abs-hil surfaces`: every friction surface's computed peak, the shipped friction tables' (scenarios/tables),
and the figures of their curves."""

from __future__ import annotations

import argparse

from abs_hil.exit_status import ExitStatus


def add_subparser(subparsers) -> None:
    p = subparsers.add_parser("surfaces", help="list the friction surfaces with their computed lambda* and mu*, "
                                               "and draw their curves")
    p.add_argument("--out", default=None, help="also draw friction_surfaces.png/.svg and friction_tables.png/.svg "
                                               "into this folder")
    p.set_defaults(func=_do)


def _do(args: argparse.Namespace) -> int:
    from abs_hil.config.scenario import SCENARIO_DIR
    from abs_hil.config.tire_tables import table_tire
    from plant_node.params import TireParams
    from plant_node.surfaces import BURCKHARDT

    shipped = sorted((SCENARIO_DIR / "tables").glob("*.csv"))
    tables = [(f"table tables/{path.name}", table_tire(path)) for path in shipped]
    print("| tire | lambda* | mu* |")
    print("|---|---|---|")
    for label, tire in [("paper (eq. 7)", TireParams())] + [
            (f"burckhardt {name}", TireParams(model="burckhardt", surface=name)) for name in BURCKHARDT] + tables:
        print(f"| {label} | {tire.optimal_slip:.4f} | {tire.peak_mu:.4f} |")
    if args.out:
        from abs_hil.analysis.figures import surfaces_figure, tables_figure
        print(surfaces_figure(args.out))
        print(tables_figure(args.out, [tire for _, tire in tables]))
    return ExitStatus.OK
