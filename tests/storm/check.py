"""Checks a PRISM model with Storm (stormpy): prints Pmax of the initial state with
Storm's sound bounds and the model's size, as one JSON line. `world_states` counts the
distinct valuations of the world module's variables (everything but the DFA's `q` and the
three-phase export's `phase` and `act`), to be compared with probsynth's MDP state count.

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
    options = stormpy.BuilderOptions([p.get_raw_formula() for p in props])
    options.set_build_state_valuations()
    model = stormpy.build_model(program, options=options)
    valuations = model.state_valuations
    world = set()
    for s in range(model.nr_states):
        v = json.loads(str(valuations.to_json(s)))
        for k in ("q", "phase", "act"):  # the DFA, and the three-phase export's stage
            v.pop(k, None)
        world.add(tuple(sorted(v.items())))
    env = stormpy.environments.sound()
    # stormpy 2.0: the min-max solver's settings, by reference (the old attribute path,
    # `solver_environment.minmax_solver_environment`, does not exist there).
    env.solver().min_max().precision = stormpy.Rational("1e-10")
    result = stormpy.model_checking(model, props[0], environment=env)
    init = model.initial_states[0]
    bounded = result[init]
    lower = bounded.lower if bounded.has_lower else bounded.value
    upper = bounded.upper if bounded.has_upper else bounded.value
    out = {
        "value": result.get_value(init),
        "bounds": [float(lower), float(upper)],
        "states": model.nr_states,
        "world_states": len(world),
        "transitions": model.nr_transitions,
        "choices": model.nr_choices,
        "storm": stormpy.__version__,
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
