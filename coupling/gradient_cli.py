"""``dynapave gradient``: exact sensitivities of pavement damage to truck parameters.

    dynapave gradient [SCENARIO.toml] --wrt drive.beta --wrt drive.stiffness [--json]

Prints, for each headline output (peak normalised aggregate load, slab-average
Miner damage and cracking at the final year), its value, the derivative with
respect to each ``--wrt`` parameter (per SI unit) and the elasticity
(relative change per relative change). Progress on stderr.
"""

from __future__ import annotations

import json
import sys

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2


def cmd_gradient(args) -> int:
    from coupling.cli import _build_scenario, _error, _Progress
    from coupling.gradient import scenario_gradient

    try:
        scenario = _build_scenario(args)
    except ValueError as err:
        _error(str(err))
        return EXIT_BAD_INPUT
    progress = _Progress()
    try:
        result = scenario_gradient(
            scenario,
            wrt=args.wrt or ["drive.beta", "drive.stiffness"],
            outputs=args.output or ("peak_aggregate_load", "slab_damage", "slab_cracking"),
            rtol=args.rtol,
            progress=progress,
            jit=False if args.no_jit else None,
        )
    except ValueError as err:
        _error(str(err))
        return EXIT_BAD_INPUT
    if args.json:
        json.dump(result.to_dict(), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(result.table())
    return EXIT_OK


def add_gradient_parser(sub) -> None:
    p = sub.add_parser(
        "gradient",
        help="exact derivatives of damage w.r.t. truck parameters",
        description=__doc__.split("\n\n")[0] + "\n\n" + __doc__.split("\n\n")[2],
    )
    p.add_argument("scenario", nargs="?", help="scenario TOML file (default: base case)")
    p.add_argument(
        "--wrt",
        action="append",
        metavar="PARAM",
        help="parameter to differentiate by (repeatable): a truck parameter such as"
        " drive.beta, drive.stiffness, drive.tire.pressure, or speed, fault_height",
    )
    p.add_argument(
        "--output",
        action="append",
        choices=("peak_aggregate_load", "slab_damage", "slab_cracking"),
        help="output to differentiate (repeatable; default all three)",
    )
    p.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a scenario key (repeatable)"
    )
    p.add_argument(
        "--rtol",
        type=float,
        default=1e-8,
        help="IDAS relative tolerance (gradients need tight ones; default 1e-8)",
    )
    p.add_argument(
        "--no-jit",
        action="store_true",
        help="do not compile the truck model with gcc (default: compile when gcc works;"
        " about 10-20 s once, then each gradient is about 3x cheaper)",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    p.set_defaults(func=cmd_gradient)
