"""Named scenario presets: current practice (the defaults) and the paper's choices.

Where the paper and current practice (AASHTOWare Pavement ME / MEPDG, PCA) differ, the
defaults follow practice and the ``"paper"`` preset follows the paper where it states
its choice; where it does not, the preset keeps the practice default and says so here.

``"paper"``, each against the default:

- ``analysis.thermal_form = "beam"``: the paper's eq. 4, ``M* = alpha g E t^3 / 12``
  (the plate moment, the default, has ``1 / (1 - nu)``);
- ``climate.built_in_curl = "0 degF"``: the paper models no built-in curl (MEPDG's
  calibrated equivalent is -10 degF);
- ``climate.gradients`` and ``climate.shares``: three levels, night -1, neutral 0 and
  day +1.5 degF/in, with 35/30/35 % of the traffic (the paper states no distribution:
  these are the illustrative levels dynapave used before it had climate bins);
- ``pavement.strength_gain = false``: the paper keeps the concrete's 28-day strength
  (modulus of rupture) constant over the life; the default follows MEPDG (NCHRP 1-37A
  Part 2 Ch. 2), whose strength grows with age (9 % above the 28-day value in the first
  year, at half a year, and 19 % in the fifteenth);
- ``pavement.foundation = "full_contact"``: the Winkler foundation as the paper's slab
  model has it, springs in tension too (the paper does not say whether PMARP let the
  slab lift off; the practice default is "tensionless", as ISLAB2000 and EverFE can
  model it);
- not changed, because the paper does not state them: the fatigue law (MEPDG), the
  cracking measures, the eq. 2 reading (cumulative passes in both: the one that gives the
  paper's own 0.5 in base case), the load repetitions (axle groups in both: the paper
  superposes within axle groups).

``pavement.strength_gain`` is a key of rigid pavements only: a flexible scenario under
the paper preset leaves it at its default (:func:`preset_overrides` of
``pavement_type="flexible"``), as the rule for the other type's keys asks
(:func:`coupling.scenario.flexible.check_pavement_type`).

Lateral wander is off in both (``traffic.wander_std = "0 in"``): the paper runs every
pass on one wheel path, and a default wander would change every default result and cost
a pass per point. Pavement ME's practice is ``traffic.wander_std = "10 in"`` about an
18 in mean wheel path (:mod:`coupling.shared.wander`).
"""

from __future__ import annotations

from dynapave.errors import ScenarioError

PRESETS: dict[str, dict] = {
    "practice": {},
    "paper": {
        "analysis.thermal_form": "beam",
        "climate.built_in_curl": "0 degF",
        "climate.gradients": ["-1 degF/in", "0 degF/in", "1.5 degF/in"],
        "climate.shares": [0.35, 0.30, 0.35],
        "pavement.strength_gain": False,
        "pavement.foundation": "full_contact",
    },
}


def preset_overrides(name: str, pavement_type: str = "rigid") -> dict:
    """The scenario overrides of preset ``name`` (``"practice"``: none, the defaults) for a
    pavement of ``pavement_type``: for ``"flexible"`` without the rigid pavements' keys
    (:data:`coupling.scenario.flexible.RIGID_ONLY_KEYS`)."""
    from coupling.scenario.flexible import RIGID_ONLY_KEYS

    try:
        out = dict(PRESETS[name])
    except KeyError:
        raise ScenarioError(
            f"preset = {name!r}: unknown; valid: {', '.join(map(repr, PRESETS))}"
        ) from None
    if pavement_type == "flexible":
        rigid = {f"pavement.{k}" for k in RIGID_ONLY_KEYS}
        out = {k: v for k, v in out.items() if k not in rigid}
    return out
