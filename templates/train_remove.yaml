# Removal: after the episode no instance of the category may be left on the surface.
templates:
  - family: clear_from_surface
    dataset: train
    description: One or two objects of a category lie on a surface; none may be left there.
    placeholders:
      object: {type: pickable_object}
      surface: {type: surface}
    starts:
      - {object: object, at: surface, count: [1, 2]}
    goal: "(not (exists (?x - {object}) (on_top ?x {surface})))"
    phrasings:
      - "Make sure no {object} is left on the {surface}."
      - "Leave no {object:plural} on the {surface}."
      - "Clear every {object} off the {surface}."
      - "Remove any {object:plural} from the {surface}."
      - "Clear the {surface} of {object:plural}."
      - "Get rid of any {object:plural} lying on the {surface}."
      - "I don't want any {object:plural} on the {surface}."
      - "The {surface} should have no {object:plural} on it."
      - "Take each {object} off the {surface}."
      - "No {object} should stay on the {surface}."
      - "See that there are no {object:plural} left on the {surface}."
