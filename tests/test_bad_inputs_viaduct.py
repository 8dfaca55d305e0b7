"""Bad inputs of a chain of decks (issue 25): every new ``[bridge]`` key and the deck-joint
output side, each refused with one paragraph naming the key, exit 2, nothing written.

The pattern of tests/test_bad_inputs.py: the command line in-process in a folder of valid
inputs and earlier results; exit 2, no traceback, the culprit named, the folder unchanged.
"""

from __future__ import annotations

import pytest

from test_bad_inputs import BASE, TRACK, edit, sweep_refuses, workspace  # noqa: F401 (fixture)

#: A valid chain of three decks (the reference deck), one speed; its outputs the mid-spans.
CHAIN = edit(edit(BASE, "spans = [23.5]          # m", "spans = [23.5, 23.5, 23.5]\njoints = true"),
             'name = "midspan"\nx = 11.75', 'name = "midspan"\nx = 35.25')
CHAIN_TRACK = edit(edit(TRACK, "spans = [23.5]          # m", "spans = [23.5, 23.5, 23.5]\njoints = true"),
                   'name = "midspan"\nx = 11.75', 'name = "midspan"\nx = 35.25')
SWEEP = ("sweep", "bad.toml", "--out", "prev", "--no-plots", "--workers", "1")


def chain(line: str, text: str = CHAIN) -> str:
    """``text`` with ``line`` added after ``joints = true``."""
    return edit(text, "joints = true\n", f"joints = true\n{line}\n")


# (id, file content, words the message holds)
CASES = [
    ("joints-text", edit(CHAIN, "joints = true", 'joints = "yes"'), ["bridge.joints", "true"]),
    ("joints-wrong-length", edit(CHAIN, "joints = true", "joints = [true]"), ["bridge.joints", "2"]),
    ("joints-item-number", edit(CHAIN, "joints = true", "joints = [true, 1]"), ["bridge.joints[1]", "true"]),
    ("joints-one-span", edit(BASE, "spans = [23.5]", "spans = [23.5]\njoints = true"),
     ["bridge.joints", "single span"]),
    ("joint-gap-without-joints", edit(BASE, "spans = [23.5]", "spans = [23.5]\njoint_gap = 0.1"),
     ["bridge.joint_gap", "joints"]),
    ("joint-gap-negative", chain("joint_gap = -0.1"), ["bridge.joint_gap", ">= 0"]),
    ("joint-gap-metres", chain("joint_gap = 50.0"), ["bridge.joint_gap", "<= 2"]),
    ("joint-gap-text", chain('joint_gap = "small"'), ["bridge.joint_gap", "number"]),
    ("bearing-count", chain("bearing_stiffness = [2e9, 2e9]"), ["bridge.bearing_stiffness", "6 values"]),
    ("bearing-negative", chain("bearing_stiffness = -2e9"), ["bridge.bearing_stiffness", "rigid"]),
    ("bearing-word", chain("bearing_stiffness = [2e9, 2e9, 2e9, \"soft\", 2e9, 2e9]"),
     ["bridge.bearing_stiffness[3]", "rigid"]),
    ("bearing-absurd", chain("bearing_stiffness = 1e30"), ["bridge.bearing_stiffness", "rigid"]),
    ("bearing-and-support", chain("bearing_stiffness = 2e9\nsupport_stiffness = 2e9"),
     ["bridge.bearing_stiffness", "not both"]),
    ("pier-count", chain("pier_stiffness = [1e10]"), ["bridge.pier_stiffness", "2 values"]),
    ("pier-zero", chain("pier_stiffness = 0.0"), ["bridge.pier_stiffness", "> 0"]),
    ("pier-at-continuous", edit(CHAIN, "joints = true", "joints = [true, false]\npier_stiffness = [1e10, 1e10]"),
     ["bridge.pier_stiffness[1]", "no joint"]),
    ("pier-mass-rigid-pier", chain("pier_mass = 2e5"), ["bridge.pier_mass", "elastic pier"]),
    ("pier-mass-negative", chain("pier_stiffness = 1e10\npier_mass = -1.0"), ["bridge.pier_mass", ">= 0"]),
    ("pier-without-joints", edit(BASE, "spans = [23.5]", "spans = [23.5, 23.5]\npier_stiffness = 1e10"),
     ["bridge.pier_stiffness", "joints"]),
    ("joint-rotation-restraint", chain('support_rotational_stiffness = ["free", "clamped", "free", "free"]'),
     ["bridge", "rotational stiffness"]),
    ("joints-with-overhangs", chain("overhangs = [2.0, 0.0]"), ["bridge", "overhangs"]),
    ("deck-ratios-count", edit(edit(CHAIN, "alpha = 0.235           # 1/s\n", "ratio = [0.01, 0.01]\n"),
                               "beta = 3.64e-4          # s\n", ""), ["bridge.damping.ratio", "one damping ratio per deck"]),
    ("deck-ratios-percent", edit(edit(CHAIN, "alpha = 0.235           # 1/s\n", "ratio = [0.01, 1.5, 0.01]\n"),
                                 "beta = 3.64e-4          # s\n", ""), ["bridge.damping.ratio[1]", "0.015"]),
    ("deck-ratios-without-joints", edit(edit(BASE, "alpha = 0.235           # 1/s\n", "ratio = [0.01]\n"),
                                        "beta = 3.64e-4          # s\n", ""), ["bridge.damping.ratio", "joints"]),
    ("output-in-gap", edit(chain("joint_gap = 0.5"), "x = 35.25", "x = 23.7"), ["output[0].x", "gap"]),
    ("output-side-word", edit(CHAIN, "x = 35.25", 'x = 23.5\nside = "up"'), ["output[0].side", "left"]),
    ("output-side-rail", CHAIN_TRACK + '\n[[output]]\nname = "rail_joint"\nx = 23.5\nlayer = "rail"\nside = "left"\n',
     ["output[1]", "deck points"]),
    ("whole-model-damping", edit(CHAIN_TRACK, "approach_length = 15.0", "approach_length = 15.0\n"
                                                                      "deck_damping_only = false"),
     ["deck_damping_only", "chain of decks"]),
]


@pytest.mark.parametrize("name, content, words", CASES, ids=[c[0] for c in CASES])
def test_bad_chain_input_is_a_clear_error(name, content, words, workspace, monkeypatch):  # noqa: F811
    sweep_refuses(workspace, content, words, monkeypatch, SWEEP)


def test_valid_chain_is_accepted():
    """The base chain of every case above is valid (so each refusal is its own key's)."""
    from railbridge.io.case_file import parse_case
    import tomllib

    case = parse_case(tomllib.loads(CHAIN))
    assert case.bridge.joints == (True, True)
    case = parse_case(tomllib.loads(CHAIN_TRACK))
    assert case.track is not None and case.bridge.has_joints
