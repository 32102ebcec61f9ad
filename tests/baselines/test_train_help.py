"""`python -m baselines.train --help` states every default (issue 22)."""
from __future__ import annotations

import argparse

from baselines.train import build_parser


def test_every_option_says_its_default():
    parser = build_parser()
    missing = []
    for action in parser._actions:
        if not action.option_strings or action.required or isinstance(action, argparse._HelpAction):
            continue
        if isinstance(action, argparse._StoreTrueAction):
            continue  # a flag: off unless given
        if "default" not in (action.help or "").lower():
            missing.append(action.option_strings[-1])
    assert not missing, f"options whose help names no default: {missing}"


def test_hyper_parameter_defaults_are_the_models():
    help_text = " ".join(build_parser().format_help().split())
    assert "(default: features_lr 0.001, physics_lr 0.01)" in help_text  # --l2
    assert "(default: wdcnn 15, wdcnn_order 15)" in help_text  # --epochs
