# Spatial Relationships: a receptacle is named by the neighbour it stands beside.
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
      - "Could you set the {object} down on the {target}?"
      - "The {object} should go on the {target}."
      - "Take the {object} and leave it on the {target}."
      - "Carry {object:a} to the {target}."

  - family: spatial_source
    dataset: spatial_relationships
    type: move_from_to
    description: Move an object from a surface named by its neighbour to a named surface.
    placeholders:
      object: {type: pickable_object}
      source: {type: surface, refer: position}
      target: {type: surface}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "Shift the {object} from the {source} across to the {target}."
      - "There is {object:a} on the {source}; bring it to the {target}."
      - "Lift {object:a} off the {source} and put it down on the {target}."
      - "The {object} lying on the {source} belongs on the {target}."
      - "Pick up the {object} from the {source} and set it on the {target}."
      - "Get {object:a} from the {source} and carry it to the {target}."
      - "Could you move the {object} on the {source} over to the {target}?"
      - "Fetch the {object} from the {source} and leave it on the {target}."

  - family: spatial_go_to
    dataset: spatial_relationships
    type: go_to
    description: Go to a receptacle named by its neighbour.
    placeholders:
      receptacle: {type: receptacle, refer: position}
    goal: "(robot_at {receptacle})"
    phrasings:
      - "Go over to the {receptacle}."
      - "Walk to the {receptacle}."
      - "Head for the {receptacle}."
      - "Could you move to the {receptacle}?"
      - "Stop next to the {receptacle}."
      - "Your goal is to reach the {receptacle}."
      - "Please stand in front of the {receptacle}."
      - "Find your way to the {receptacle}."
