"""Checks a PRISM model with Storm (stormpy): prints Pmax of the initial state with
Storm's sound bounds and the model's size, as one JSON line.

usage: check.py MODEL.nm PROPS.props
"""
import json
import sys

import stormpy
import stormpy.environments


def main():
    model_path, props_path = sys.argv[1], sys.argv[2]
    program = stormpy.parse_prism_program(model_path)
    with open(props_path) as f:
        props = stormpy.parse_properties(f.read(), program)
    model = stormpy.build_model(program, props)
    env = stormpy.environments.sound()
    try:
        env.solver_environment.minmax_solver_environment.precision = stormpy.Rational("1e-10")
    except Exception:  # older bindings: keep the sound default precision
        pass
    result = stormpy.model_checking(model, props[0], environment=env)
    init = model.initial_states[0]
    bounded = result[init]
    lower = bounded.lower if bounded.has_lower else bounded.value
    upper = bounded.upper if bounded.has_upper else bounded.value
    out = {
        "value": result.get_value(init),
        "bounds": [float(lower), float(upper)],
        "states": model.nr_states,
        "transitions": model.nr_transitions,
        "choices": model.nr_choices,
        "storm": stormpy.__version__,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
