# Spatial Relationships: move an object to a surface named only by the neighbour it stands beside
# ("the surface to the left of the sink"), never by its own noun. Neighbours come from the house's
# geometry, so the same words mean different surfaces in different houses: the agent must look.
templates:
  - family: spatial_target
    dataset: spatial_relationships
    type: move_to
    description: Move an object to a surface named by its neighbour; the source is hidden.
    placeholders:
      object: {type: pickable_object}
      target: {type: surface, refer: position}
      source: {type: surface, hidden: true}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Put {object:a} down on the {target}."
      - "Bring the {object} to the {target}."
      - "Find the {object} and place it on the {target}."
      - "Move {object:a} over to the {target}."
      - "Could you set the {object} on the {target}?"
      - "The {object} goes on the {target}."
      - "Leave the {object} on the {target}."
      - "Carry {object:a} to the {target}."

  - family: spatial_target_from
    dataset: spatial_relationships
    type: move_from_to
    description: Move an object from a named surface to a surface named by its neighbour.
    placeholders:
      object: {type: pickable_object}
      source: {type: surface}
      target: {type: surface, refer: position}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Shift {object:a} from the {source} to the {target}."
      - "Take the {object} off the {source}, onto the {target}."
      - "Bring the {object} from the {source} to the {target}."
      - "From the {source}, put the {object} on the {target}."
      - "Get {object:a} from the {source} for the {target}."
      - "Could you move the {object} from the {source} to the {target}?"
      - "Fetch the {object} from the {source}; leave it on the {target}."
      - "Lift {object:a} off the {source} onto the {target}."
