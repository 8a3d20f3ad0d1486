"""Checks the product MDP of `probsynth export explicit` with Storm (stormpy): builds the
model from Storm's explicit files, checks `Pmax=? [ F "accept" ]` with Storm's sound
settings, and prints the value at the initial state, the bounds, the model's size and the
seconds of Storm's model-checking call alone, as one JSON line.

usage: check_explicit.py NAME.storm.tra NAME.storm.lab [PRECISION]
"""
import json
import sys
import time

import stormpy
import stormpy.environments


def main():
    tra, lab = sys.argv[1], sys.argv[2]
    precision = sys.argv[3] if len(sys.argv) > 3 else "1e-6"
    t0 = time.perf_counter()
    model = stormpy.build_model_from_explicit(tra, lab)
    build_s = time.perf_counter() - t0
    prop = stormpy.parse_properties('Pmax=? [ F "accept" ]')[0]
    env = stormpy.environments.sound()
    try:
        env.solver_environment.minmax_solver_environment.precision = stormpy.Rational(precision)
    except Exception:  # older bindings: keep the sound default precision
        pass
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
    }))


if __name__ == "__main__":
    main()
