# Context: single-object rearrangements whose object is implied by a situation it fits (one of its
# catalogue uses).
templates:
  - family: context_bring
    dataset: context
    type: move_to
    description: Put on a surface the object a situation calls for; its source is hidden.
    placeholders:
      object: {type: pickable_object, refer: use}
      target: {type: surface}
      source: {type: surface, hidden: true}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "I want to {object}. Put the thing I need on the {target}."
      - "Someone is about to {object}; leave what they need on the {target}."
      - "Put whatever I would use to {object} on the {target}."
      - "I am getting ready to {object}. Please set out the right object on the {target}."
      - "Help me {object} by bringing the right item to the {target}."
      - "We need to {object}, so find the object for the job and place it on the {target}."
      - "To {object}, I need something. Bring it to the {target}."
      - "Soon I will {object}. Could you put what I need on the {target}?"


  - family: context_bring_from
    dataset: context
    type: move_from_to
    description: Move the object a situation calls for from a named surface to another.
    placeholders:
      object: {type: pickable_object, refer: use}
      source: {type: surface}
      target: {type: surface}
    distinct: [[source, target]]
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (on_top ?x {target}))"
    phrasings:
      - "I want to {object}. Bring what I need from the {source} to the {target}."
      - "Someone will {object}; move what they need from the {source} to the {target}."
      - "What I use to {object} is on the {source}. Put it on the {target}."
      - "To {object}, I need something from the {source}; set it on the {target}."
      - "Help me {object}: move the right item from the {source} to the {target}."
      - "We need to {object}. Carry the right object from the {source} to the {target}."
      - "Soon I will {object}. Move what I need from the {source} to the {target}."
      - "I'm about to {object}; fetch what I need from the {source} for the {target}."
