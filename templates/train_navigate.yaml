# Going somewhere and finding an object to hold.
templates:
  - family: go_to_receptacle
    dataset: train
    type: go_to
    description: Navigate to a receptacle.
    placeholders:
      receptacle: {type: receptacle}
    goal: "(robot_at {receptacle})"
    phrasings:
      - "Go to the {receptacle}."
      - "Walk over to the {receptacle}."
      - "Navigate to the {receptacle}."
      - "Head to the {receptacle}."
      - "Please go to the {receptacle}."
      - "Move next to the {receptacle}."
      - "Could you go over to the {receptacle}?"
      - "Make your way to the {receptacle}."
      - "Stand by the {receptacle}."
      - "Your destination is the {receptacle}."
      - "Drive up to the {receptacle}."

  - family: find_and_hold
    dataset: train
    type: find
    description: Find an object (on a surface or in a closed container) and hold it.
    placeholders:
      object: {type: pickable_object}
      source: {type: receptacle, hidden: true}
    starts:
      - {object: object, at: source}
    goal: "(exists (?x - {object}) (holding ?x))"
    phrasings:
      - "Find {object:a} and pick it up."
      - "Pick up the {object}."
      - "Look for the {object} and hold it."
      - "Grab {object:a}."
      - "Get hold of the {object}."
      - "Find the {object} and keep it in your hand."
      - "Could you pick up {object:a}?"
      - "Search for the {object} and lift it."
      - "I need you to hold the {object}."
      - "Locate {object:a} and take it."
      - "Go get the {object} and hold on to it."
