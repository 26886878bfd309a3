"""The batched env's step: every copy's state, skill, reward, observation and mask written into arrays by one loop.

The loop re-implements the standard skill table (domain/table.py) the way env/state.py's fast path
does, on arrays: a copy's robot is at `location` (0 is the start), holds object slot `held` (-1:
nothing), each object slot lies at `at` (a location, -1: held) and each container's door is in
`opened`. The reward, the ends and the observation follow env/env.py and env/wrappers.py line for
line; tests/env/test_vector.py holds the batch to `TokenObservation(LanguageRearrangementEnv)` step
by step. Compiled by numba when it is installed (the `learn` extra): as plain Python the same loop
runs about 60 times slower (bench/vecenv.py prints both).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from langbench.env.vector_tables import AND, CLOSED, FALSE, HAND_FREE, HOLDING, NOT, OPENED, RESTS, ROBOT_AT

try:
    from numba import njit
except ImportError:  # the loop runs as plain Python, slowly
    def njit(*args: Any, **kwargs: Any) -> Any:
        return args[0] if args and callable(args[0]) else (lambda function: function)

NAV, PICK, PLACE, OPEN, CLOSE, STOP = range(6)
NOT_IN_SCENE, AT_START, HAND_FULL, NOT_HERE, IS_CLOSED, HAND_EMPTY, NOT_THERE, DOES_NOT_OPEN, ALREADY_OPEN, ALREADY_CLOSED = range(10)
DOOR_CLOSED, DOOR_OPEN = 0, 1
KEEP = -2  # new_episode: leave the copy as it is (-1: step it with its action; >= 0: start that episode)
SUCCESS_REWARD, SUBGOAL_REWARD, INVALID_PENALTY, STEP_PENALTY = 10.0, 5.0, 0.1, 0.01


@njit(cache=True, inline="always")
def _holds(ops: np.ndarray, start: int, length: int, n: int, location: np.ndarray, held: np.ndarray, at: np.ndarray,
           opened: np.ndarray, stack: np.ndarray) -> bool:
    top = 0
    for i in range(start, start + length):
        op, a, b = ops[i, 0], ops[i, 1], ops[i, 2]
        if op == FALSE:
            value = False
        elif op == ROBOT_AT:
            value = location[n] == a
        elif op == HAND_FREE:
            value = held[n] < 0
        elif op == HOLDING:
            value = held[n] == a
        elif op == RESTS:
            value = at[n, a] == b
        elif op == OPENED:
            value = opened[n, a]
        elif op == CLOSED:
            value = not opened[n, a]
        elif op == NOT:
            top -= 1
            value = not stack[top]
        elif op == AND:
            value = True
            for _ in range(a):
                top -= 1
                value = value and stack[top]
        else:  # OR (vector_tables.OR)
            value = False
            for _ in range(a):
                top -= 1
                value = value or stack[top]
        stack[top] = value
        top += 1
    return stack[0]


@njit(cache=True, inline="always")
def _apply(kind: int, argument: int, n: int, e: int, location: np.ndarray, held: np.ndarray, at: np.ndarray, opened: np.ndarray,
           objects: np.ndarray, category: np.ndarray, in_scene: np.ndarray, container: np.ndarray) -> int:
    """One skill in place (env/state.py's fast path); the failure's index, or -1."""
    here = location[n]
    if kind == NAV:
        if not in_scene[e, argument]:
            return NOT_IN_SCENE
        location[n] = argument
        return -1
    if kind == PICK:
        if here == 0:
            return AT_START
        if held[n] >= 0:
            return HAND_FULL
        if container[e, here] and not opened[n, here]:
            return IS_CLOSED
        for o in range(objects[e]):  # slots are in id order: the smallest id of the category is picked
            if at[n, o] == here and category[e, o] == argument:
                at[n, o] = -1
                held[n] = o
                return -1
        return NOT_HERE
    if kind == PLACE:
        if held[n] < 0:
            return HAND_EMPTY
        if argument != here:
            return NOT_THERE if in_scene[e, argument] else NOT_IN_SCENE
        if container[e, here] and not opened[n, here]:
            return IS_CLOSED
        at[n, held[n]] = here
        held[n] = -1
        return -1
    opening = kind == OPEN
    if not in_scene[e, argument]:
        return NOT_IN_SCENE
    if argument != here:
        return NOT_THERE
    if not container[e, argument]:
        return DOES_NOT_OPEN
    if opened[n, argument] == opening:
        return ALREADY_OPEN if opening else ALREADY_CLOSED
    opened[n, argument] = opening
    return -1


@njit(cache=True, inline="always")
def _emit(phrase: int, feedback: np.ndarray, n: int, position: int, bank: np.ndarray, phrase_start: np.ndarray,
          phrase_length: np.ndarray) -> int:
    """Append a phrase's tokens to row n of the feedback, cut at its length; the next position."""
    first = phrase_start[phrase]
    count = min(phrase_length[phrase], feedback.shape[1] - position)
    for i in range(count):
        feedback[n, position + i] = bank[first + i]
    return position + max(count, 0)


@njit(cache=True, inline="always")
def _observe(n: int, e: int, action: int, failure: int, catalogue: Any, episodes: Any, state: Any, out: Any) -> None:
    """Row n of every observation array and of the mask, after `action` (-1: after reset) and its `failure` (-1: none)."""
    (_, _, door_slot, by_name, at_phrase, beside, door, nothing, see, and_, thing, holding_phrase, failure_phrase, bank, phrase_start,
     phrase_length, masked_rows, pick_row, place_row, open_row, close_row) = catalogue
    objects, category, _, _, _, container, _, left, right, instruction, _, _, _, _, _, _, _ = episodes
    location, held, at, opened, _, _, _, visited, last_action, counts = state
    o_instruction, o_feedback, o_location, o_holding, o_visible, o_opened, o_left, o_right, o_visited, o_last, masks = out
    here, before = location[n], o_location[n]
    if action < 0:  # a new episode: the instruction stays for all its steps
        for i in range(o_instruction.shape[1]):
            o_instruction[n, i] = instruction[e, i]
    o_location[n] = here
    o_holding[n] = 0 if held[n] < 0 else category[e, held[n]] + 1
    o_left[n], o_right[n] = left[e, here], right[e, here]
    if action < 0:
        for i in range(o_visited.shape[1]):
            o_visited[n, i] = 0
    if here != 0:
        visited[n, here] = 1
        o_visited[n, here] = 1
    o_last[n] = last_action[n]
    for i in range(o_opened.shape[1]):
        o_opened[n, i] = 2  # Door.UNKNOWN
    slot = door_slot[here]
    if slot >= 0:
        o_opened[n, slot] = DOOR_OPEN if opened[n, here] else DOOR_CLOSED
    for c in range(counts.shape[1]):
        counts[n, c] = 0
    is_container = container[e, here]
    seen = here != 0 and (not is_container or opened[n, here])
    items, only = 0, -1
    if seen:
        for o in range(objects[e]):
            if at[n, o] == here:
                c = category[e, o]
                if counts[n, c] == 0:
                    items, only = items + 1, c
                counts[n, c] += 1
    hand_free = held[n] < 0
    for c in range(counts.shape[1]):  # with each category's pick: allowed when it is seen and the hand is free
        o_visible[n, c] = counts[n, c]
        if pick_row[c] >= 0:
            masks[n, pick_row[c]] = hand_free and counts[n, c] > 0
    position = _emit(at_phrase[here], o_feedback, n, 0, bank, phrase_start, phrase_length)
    if here != 0:
        position = _emit(beside[left[e, here], right[e, here]], o_feedback, n, position, bank, phrase_start, phrase_length)
    if is_container:
        position = _emit(door[here, 1 if opened[n, here] else 0], o_feedback, n, position, bank, phrase_start, phrase_length)
    if seen:
        if items == 0:
            position = _emit(nothing, o_feedback, n, position, bank, phrase_start, phrase_length)
        else:
            position = _emit(see, o_feedback, n, position, bank, phrase_start, phrase_length)
            if items == 1:
                position = _emit(thing[only, counts[n, only]], o_feedback, n, position, bank, phrase_start, phrase_length)
            else:
                listed = 0
                for c in by_name:  # sorted by category name, as the Observer lists them
                    if counts[n, c] > 0:
                        listed += 1
                        if listed == items:
                            position = _emit(and_, o_feedback, n, position, bank, phrase_start, phrase_length)
                        position = _emit(thing[c, counts[n, c]], o_feedback, n, position, bank, phrase_start, phrase_length)
    if held[n] >= 0:
        position = _emit(holding_phrase[category[e, held[n]]], o_feedback, n, position, bank, phrase_start, phrase_length)
    if failure >= 0:
        position = _emit(failure_phrase[action, failure, here], o_feedback, n, position, bank, phrase_start, phrase_length)
    for i in range(position, o_feedback.shape[1]):  # the last line's tail; a phrase holds no PAD, so its first PAD ends it
        if o_feedback[n, i] == 0:
            break
        o_feedback[n, i] = 0
    # env/wrappers.py's action_mask: only what the observation proves invalid; nav and STOP stay True. The picks are set
    # above; of the rest only the last location's rows can be True, so only they are cleared (all of them at a reset)
    if action < 0:
        for i in masked_rows:
            masks[n, i] = False
    else:
        for row in (place_row[before], open_row[before], close_row[before]):
            if row >= 0:
                masks[n, row] = False
    if held[n] >= 0 and place_row[here] >= 0 and (door_slot[here] < 0 or opened[n, here]):
        masks[n, place_row[here]] = True
    if slot >= 0:
        row = close_row[here] if opened[n, here] else open_row[here]
        if row >= 0:
            masks[n, row] = True


@njit(cache=True)
def advance(actions: np.ndarray, new_episode: np.ndarray, harder: bool, budget: int, catalogue: Any, episodes: Any, state: Any,
            out: Any, rewards: np.ndarray, terminated: np.ndarray, truncated: np.ndarray, success: np.ndarray, failures: np.ndarray,
            disturbed: np.ndarray, stack: np.ndarray) -> None:
    """Every copy one step: a copy with new_episode[n] >= 0 starts that episode instead (reward 0, no end), one with KEEP is left alone."""
    action_kind, action_argument = catalogue[0], catalogue[1]
    (objects, category, start, named, in_scene, container, opened0, _, _, _, goal, subgoals, subgoal_count, origin, ops, program_start,
     program_length) = episodes
    location, held, at, opened, episode, steps, progress, visited, last_action, _ = state
    for n in range(actions.shape[0]):
        e = new_episode[n]
        if e == KEEP:
            continue
        rewards[n], terminated[n], truncated[n], success[n], failures[n] = 0.0, False, False, False, -1
        if e >= 0:
            episode[n], location[n], held[n], steps[n], progress[n] = e, origin[e], -1, 0, 0
            at[n, :] = start[e, : at.shape[1]]
            opened[n, :] = opened0[e]
            visited[n, :] = 0
            last_action[n] = action_kind.shape[0]  # none yet
            disturbed[n] = 0
            _observe(n, e, -1, -1, catalogue, episodes, state, out)
            continue
        e = episode[n]
        a = actions[n]
        last_action[n] = a
        kind = action_kind[a]
        steps[n] += 1
        reward = -STEP_PENALTY
        failure = -1
        won = ended = False
        if kind == STOP:
            ended = True
        else:
            failure = _apply(kind, action_argument[a], n, e, location, held, at, opened, objects, category, in_scene, container)
            if failure >= 0:
                reward -= INVALID_PENALTY
                ended = harder
            else:
                reached = 0
                first = subgoals[e]
                while progress[n] < subgoal_count[e]:
                    k = first + progress[n]
                    if not _holds(ops, program_start[k], program_length[k], n, location, held, at, opened, stack):
                        break
                    progress[n] += 1
                    reached += 1
                reward += SUBGOAL_REWARD * reached
                if not harder and _holds(ops, program_start[goal[e]], program_length[goal[e]], n, location, held, at, opened, stack):
                    won = ended = True
        if failure < 0 and (kind == PICK or kind == PLACE):  # only these move an object: otherwise the count stands
            moved = 0
            for o in range(objects[e]):
                if not named[e, o] and at[n, o] != start[e, o]:
                    moved += 1
            disturbed[n] = moved
        moved = disturbed[n]
        if kind == STOP:
            won = harder and moved == 0 and _holds(ops, program_start[goal[e]], program_length[goal[e]], n, location, held, at, opened, stack)
        if won:
            reward += SUCCESS_REWARD
        rewards[n], terminated[n], success[n], failures[n] = reward, ended, won, failure
        truncated[n] = not ended and steps[n] >= budget
        _observe(n, e, a, failure, catalogue, episodes, state, out)
