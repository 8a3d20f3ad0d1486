"""Builds a PRISM-games export (`export prism --game`) with Storm and solves the game on
Storm's matrix, independently of probsynth: value iteration from below on the
robot's (max) and the adversary's (min) states of the model Storm built, until the
largest change is below 1e-13 (a lower bound of the least fixpoint, which is the
game's value). Storm 2.0's Python bindings build stochastic games but do not model-check
them, hence the iteration here. Prints one JSON line: states, value at the initial state.

usage: game.py MODEL.prism PROPS.props
"""
import json
import sys

import stormpy


def main():
    model_path, props_path = sys.argv[1], sys.argv[2]
    program = stormpy.parse_prism_program(model_path)
    with open(props_path) as f:
        props = stormpy.parse_properties(f.read(), program)
    model = stormpy.build_model(program, props)
    n = model.nr_states
    goal = set(model.labeling.get_states("goal"))
    m = model.transition_matrix
    rows = []
    for s in range(n):
        choices = []
        for r in range(m.get_row_group_start(s), m.get_row_group_end(s)):
            choices.append([(e.column, e.value) for e in m.get_row(r)])
        rows.append(choices)
    player = [model.get_player_of_state(s) for s in range(n)]
    # The robot is the first player declared.
    x = [1.0 if s in goal else 0.0 for s in range(n)]
    for _ in range(1_000_000):
        change = 0.0
        for s in range(n):
            if s in goal or not rows[s]:
                continue
            vals = [sum(p * x[t] for t, p in c) for c in rows[s]]
            v = max(vals) if player[s] == 0 else min(vals)
            change = max(change, abs(v - x[s]))
            x[s] = v
        if change < 1e-13:
            break
    print(json.dumps({"states": n, "value": x[model.initial_states[0]]}))


if __name__ == "__main__":
    main()
