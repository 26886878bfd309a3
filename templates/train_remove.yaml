# Removal: one object, the only one of its category, must leave the surface (no 'every'/'each': train never says 'for all').
templates:
  - family: clear_from_surface
    dataset: train
    type: move_off
    description: An object lies on a surface (the only one of its category in the house); it must be put down elsewhere.
    placeholders:
      object: {type: pickable_object}
      surface: {type: surface}
    starts:
      - {object: object, at: surface}
    goal: "(and (hand_empty) (not (exists (?x - {object}) (on_top ?x {surface}))))"
    phrasings:
      - "Move the {object} off the {surface}."
      - "Take the {object} off the {surface}."
      - "Get the {object} off the {surface}."
      - "Remove the {object} from the {surface}."
      - "Put the {object} somewhere other than the {surface}."
      - "The {object} should not be on the {surface}."
      - "Clear the {object} off the {surface}."
      - "I don't want the {object} on the {surface}."
      - "Lift the {object} off the {surface}."
      - "Please move the {object} away from the {surface}."
      - "Could you take the {object} off the {surface}?"
