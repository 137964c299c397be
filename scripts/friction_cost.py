#!/usr/bin/env python3
"""What one friction evaluation costs on each curve (timeit): `curve.mu(slip)` called, and one
plant step (Plant.advance, where the curve is inlined), on eq. (7), Burckhardt's dry asphalt and
the shipped table sampled from it. The slips sweep the curve's range as a braking does.

    nice -n 19 .venv/bin/python scripts/friction_cost.py
"""

from __future__ import annotations

import timeit

from abs_hil.config.scenario import load_scenario

REPEATS = 7


def _best_ns(stmt, number: int) -> float:
    return min(timeit.repeat(stmt, number=1, repeat=REPEATS)) / number * 1e9


def main() -> None:
    from plant_node.friction import make_friction
    from plant_node.plant import make_plant

    curves = {"paper (eq. 7)": ["tire.model=paper"],
              "burckhardt dry_asphalt": ["tire.model=burckhardt", "tire.surface=dry_asphalt"],
              "table burckhardt_dry.csv (23 points)": ["tire.model=table",
                                                       "tire.table.csv_path=scenarios/tables/burckhardt_dry.csv"]}
    slips = [0.3 * i / 999 for i in range(1000)]
    frames = 2000
    print("| curve | curve.mu(slip) | Plant.advance, per step |")
    print("|---|---|---|")
    for name, sets in curves.items():
        scn = load_scenario("paper", sets)
        mu = make_friction(scn.tire).mu

        def calls() -> None:
            for s in slips:
                mu(s)

        def empty() -> None:
            for s in slips:
                pass

        call_ns = _best_ns(calls, len(slips)) - _best_ns(empty, len(slips))

        def steps() -> None:
            plant = make_plant(scn)          # a braking from touchdown: the slip rises to lambda*
            for _ in range(frames):
                plant.advance(9000.0, scn.plant.steps_per_frame)

        step_ns = _best_ns(steps, frames * scn.plant.steps_per_frame)
        print(f"| {name} | {call_ns:.0f} ns | {step_ns:.0f} ns |")


if __name__ == "__main__":
    main()
