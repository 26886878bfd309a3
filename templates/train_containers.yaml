# Opening and closing the fridge and the drawers, alone and together with a move.
templates:
  - family: open_container
    dataset: train
    type: open
    description: Open a container that starts closed.
    placeholders:
      container: {type: container}
    goal: "(opened {container})"
    phrasings:
      - "Open the {container}."
      - "Please open the {container}."
      - "Could you open the {container}?"
      - "Pull the {container} open."
      - "Go to the {container} and open it."
      - "I need the {container} open."
      - "Leave the {container} open."
      - "Get the {container} open for me."
      - "The {container} should be open."
      - "Make sure the {container} is open."
      - "Swing the {container} open."

  - family: close_container
    dataset: train
    type: close
    description: Close a container that starts open.
    placeholders:
      container: {type: container}
    start_open: {container: 1.0}
    goal: "(closed {container})"
    phrasings:
      - "Close the {container}."
      - "Please close the {container}."
      - "Could you shut the {container}?"
      - "Push the {container} shut."
      - "Go to the {container} and close it."
      - "Somebody left the {container} open; close it."
      - "Shut the {container}."
      - "The {container} should be closed."
      - "Make sure the {container} is closed."
      - "Don't leave the {container} open; close it."
      - "I'd like the {container} closed."

  - family: store_and_leave_open
    dataset: train
    type: move_to
    description: Put an object inside a container and leave the container open.
    placeholders:
      object: {type: pickable_object}
      container: {type: container}
      source: {type: surface, hidden: true}
    starts:
      - {object: object, at: source}
    goal: "(and (exists (?x - {object}) (inside ?x {container})) (opened {container}))"
    phrasings:
      - "Put {object:a} in the {container} and leave the {container} open."
      - "Open the {container}, put the {object} inside and keep the {container} open."
      - "Place the {object} in the {container}, but don't close the {container}."
      - "Store {object:a} in the {container} and keep the {container} open."
      - "The {object} goes in the {container}; leave the {container} open afterwards."
      - "Put the {object} away in the {container} without closing the {container}."
      - "Get {object:a} into the {container} and let the {container} stay open."
      - "Move the {object} into the {container}; the {container} should end up open."
      - "Load the {object} into the {container} and do not shut the {container}."
      - "Find the {object}, put it in the {container}, and leave the {container} open."
      - "I want the {object} inside the {container} and the {container} left open."

  - family: take_out_and_close
    dataset: train
    type: move_from_to
    description: An object lies in an open container; move it to a surface, then close the container.
    placeholders:
      object: {type: pickable_object}
      container: {type: container}
      target: {type: surface}
    starts:
      - {object: object, at: container}
    start_open: {container: 1.0}
    goal: "(and (exists (?x - {object}) (on_top ?x {target})) (closed {container}))"
    phrasings:
      - "Take the {object} out of the {container}, put it on the {target} and close the {container}."
      - "Move the {object} from the {container} to the {target}, then shut the {container}."
      - "Get {object:a} from the {container}, set it on the {target} and close the {container}."
      - "Put the {object} that is in the {container} on the {target}, and close the {container} too."
      - "Unload the {object} from the {container} onto the {target}, then shut the {container}."
      - "Bring the {object} from the {container} to the {target} and don't leave the {container} open."
      - "Remove {object:a} from the {container}, place it on the {target}, then close the {container}."
      - "Close the {container} once the {object} inside it is on the {target}."
      - "The {object} should be on the {target} and the {container} closed."
      - "Fetch the {object} from the {container}, leave it on the {target} and push the {container} shut."
      - "Carry {object:a} out of the {container} to the {target}; afterwards close the {container}."
