"""The table of hands: every ``hand.model`` value, and the one place outside
bh_drake/hands/ that names them (as import paths, loaded when asked for). A
hand is a ``bh_drake.hands.base.Hand``; ``hand.model`` is a name of ``HANDS``
or a dotted path ``package.module:factory`` (the form of the controllers'
plug-ins), the factory called with no arguments."""
from __future__ import annotations

import functools
import importlib

from .. import compiled
from ..config import Config, ConfigError
from .base import Hand

HANDS = {"paper": "bh_drake.hands.paper.hand:PaperHand",
         "bh8_280": "bh_drake.hands.bh8_280.hand:Bh8Hand",
         "allegro": "bh_drake.hands.allegro.hand:AllegroHand"}


def unchecked_hands():
    """(hand.model, an instance) of each of HANDS, unchecked (checking a hand
    builds its plant; what the command line reads of them before a run does not
    need it)."""
    for model, path in HANDS.items():
        module_name, _, attr = path.partition(":")
        yield model, getattr(importlib.import_module(module_name), attr)()


def import_hands() -> None:
    """Import each hand module of HANDS: the config types a hand registers
    (``config.register_driver_config``) are known before a config is read."""
    for path in HANDS.values():
        importlib.import_module(path.partition(":")[0])


def lcm_preset() -> str:
    """The preset of driver-sim and loop-study: the first hand of HANDS with a
    driver over LCM (Hand.lcm) gives its HandLcm.preset."""
    return next(made.lcm().preset for _, made in unchecked_hands() if made.lcm() is not None)


def own_experiments() -> dict:
    """{name: (hand.model, HandExperiment)} of the experiments only some hands
    of HANDS run (Hand.own_experiments), each its first hand in the table's
    order. Read from the classes' instances unchecked: the command line builds
    its subcommands from it, and checking a hand builds its plant."""
    out = {}
    for model, made in unchecked_hands():
        for name, exp in made.own_experiments().items():
            out.setdefault(name, (model, exp))
    return out


@functools.lru_cache(maxsize=None)
def hand(model: str) -> Hand:
    """The Hand of a ``hand.model`` value (one instance per value: hands cache
    their kinematics); ConfigError naming hand.model if there is none."""
    path = HANDS.get(model, model)
    if ":" not in path:
        raise ConfigError("hand.model", model, "one of " + ", ".join(HANDS)
                          + " or a dotted path package.module:factory")
    module_name, _, attr = path.partition(":")
    try:
        factory = getattr(importlib.import_module(module_name), attr)
    except Exception as e:          # a user's module may fail in any way
        raise ConfigError("hand.model", model, f"an importable package.module:factory "
                          f"that makes a Hand ({type(e).__name__}: {e})") from None
    missing = sorted(getattr(factory, "__abstractmethods__", ()))
    if missing:
        raise ConfigError("hand.model", model, f"a Hand that defines {', '.join(missing)}() "
                          f"(bh_drake.hands.base.Hand's required members)")
    try:
        made = factory()
    except Exception as e:
        raise ConfigError("hand.model", model, f"a factory that makes a Hand "
                          f"({type(e).__name__}: {e})") from None
    if not isinstance(made, Hand):
        raise ConfigError("hand.model", model,
                          f"a factory that returns a bh_drake.hands.base.Hand, not "
                          f"{type(made).__name__}")
    try:
        made.check_interface()
    except ValueError as e:
        raise ConfigError("hand.model", model, f"a Hand that defines {e}") from None
    except Exception as e:          # its model may not parse, a tip body not exist
        raise ConfigError("hand.model", model, f"a Hand whose model and fingers load "
                          f"({type(e).__name__}: {str(e).splitlines()[0]})") from None
    return made


def hand_of(cfg: Config) -> Hand:
    return hand(cfg.hand.model)


def hand_names(which) -> list[str]:
    """The names of HANDS whose hand satisfies ``which(hand)``."""
    return [name for name in HANDS if which(hand(name))]


def warm_up() -> float:
    """Every compiled kernel called once, the core's and each hand's of HANDS
    (compiled.warm_up): before a run over LCM starts its clock. Seconds."""
    return compiled.warm_up(made for _, made in unchecked_hands())
