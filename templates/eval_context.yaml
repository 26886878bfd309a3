# Context: single-object rearrangements whose object is implied by a situation it fits (one of its
# catalogue uses), never by where it lies: the source is hidden, so the situation alone picks the
# object out. Categories that could serve the same situation are kept out of the scene.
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
      - "I am getting ready to {object}. Set out the right object on the {target}."
      - "Help me {object} by bringing the right item to the {target}."
      - "We need to {object}; put the right thing on the {target}."
      - "To {object}, I need something. Bring it to the {target}."
      - "Soon I will {object}. Could you put what I need on the {target}?"
      - "I'd like to {object}. Bring what I need to the {target}."
      - "Time to {object}! Leave what I need on the {target}."
      - "Put what it takes to {object} on the {target}."
      - "I'm about to {object}; place what I need on the {target}."
      - "What would I use to {object}? Put it on the {target}."
      - "Please put on the {target} what I need to {object}."
      - "Find what someone needs to {object} and place it on the {target}."
      - "My plan is to {object}, so bring the right thing to the {target}."
