# Context: a situation implies the object through one of its catalogue uses.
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

  - family: context_hold
    dataset: context
    type: find
    description: Find and hold the object a situation calls for.
    placeholders:
      object: {type: pickable_object, refer: use}
      source: {type: receptacle, hidden: true}
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (holding ?x))"
    phrasings:
      - "I need to {object}. Find the thing for it and pick it up."
      - "Pick up what I would need to {object}."
      - "Someone wants to {object}; grab the object that helps with that."
      - "Hold the item I could use to {object}."
      - "To {object}, I need one thing. Find it and keep it in your hand."
      - "I am going to {object}. Get hold of what I need."
      - "Could you pick up the right object so that I can {object}?"
      - "Help me {object}: locate the right item and hold it."
