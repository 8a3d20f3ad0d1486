"""Checks the product MDP of `probsynth export explicit` with Storm (stormpy): builds the
model from Storm's explicit files, checks `Pmax=? [ F "accept" ]` with Storm's sound
settings, and prints the value at the initial state, the bounds, the model's size and the
seconds of Storm's model-checking call alone, as one JSON line.

usage: check_explicit.py NAME.storm.tra NAME.storm.lab [PRECISION] [--method M] [--absolute]

PRECISION (default 1e-6) is the min-max solver's; relative to the value unless
--absolute (probsynth's `--epsilon` is absolute). M is a Storm min-max method, e.g.
topological (the sound default), interval-iteration, sound-value-iteration,
optimistic-value-iteration, policy-iteration.
"""
import json
import sys
import time

import stormpy
import stormpy.environments


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    flags = sys.argv[1:]
    tra, lab = args[0], args[1]
    precision = args[2] if len(args) > 2 else "1e-6"
    method = flags[flags.index("--method") + 1] if "--method" in flags else None
    if method:
        args.remove(method)
    t0 = time.perf_counter()
    model = stormpy.build_model_from_explicit(tra, lab)
    build_s = time.perf_counter() - t0
    prop = stormpy.parse_properties('Pmax=? [ F "accept" ]')[0]
    env = stormpy.environments.sound()
    mm = env.solver().min_max()  # by reference
    mm.precision = stormpy.Rational(precision)
    mm.relative_termination_criterion = "--absolute" not in flags
    if method:
        mm.method = getattr(stormpy.environments.MinMaxMethod, method.upper().replace("-", "_"))
    t1 = time.perf_counter()
    result = stormpy.model_checking(model, prop, environment=env)
    check_s = time.perf_counter() - t1
    init = model.initial_states[0]
    bounded = result[init]
    lower = bounded.lower if getattr(bounded, "has_lower", False) else result.get_value(init)
    upper = bounded.upper if getattr(bounded, "has_upper", False) else result.get_value(init)
    print(json.dumps({
        "value": result.get_value(init),
        "bounds": [float(lower), float(upper)],
        "states": model.nr_states,
        "transitions": model.nr_transitions,
        "choices": model.nr_choices,
        "build_s": build_s,
        "check_s": check_s,
        "storm": stormpy.__version__,
        "method": str(mm.method).split(".")[-1].lower(),
        "precision": precision,
        "relative": mm.relative_termination_criterion,
    }))


if __name__ == "__main__":
    main()
