# The datasets langbench generates (paper Table 1). A split draws its templates from the
# families whose `dataset` is listed, its houses from a house set (train houses are never used
# by an evaluation split except Train itself), and its objects from a category set
# (training: the 28 training categories; heldout: the 5 Novel Objects categories; all).
# `mix` weighs task types (each family's `type:`); a type's families share its weight equally,
# a type at 0 gets no episodes; without a mix every family weighs the same. A mix lists every type
# of the split's families (`langbench templates lint` reports one left out, which would silently
# get no episodes).
# `instructions`: `any` draws sentences freely; `spread` uses every sentence of a family before
# any repeats, and spreads repeats evenly; `distinct` never repeats a sentence (families that run
# out give their share to others; the manifest records how the mix moved); `disjoint_from_train`
# spreads over the sentences the train split never uses (New Scenes).
# `role`: train or evaluation (the default); `aggregate`: the paper's group an evaluation split
# counts in (paraphrastic_robustness or behavior_generalization; Total is both), or none. evaluate,
# stats and validate read roles, aggregates and the order of this file.
# `held_back_salt` salts the digests of sentence words that choose the tenth of each family's
# sentences held back from train for New Scenes: the choice depends on the words alone, never on
# the seed or the number of episodes (a file without it uses the packaged salt).
# Add a split by adding an entry, in this file or in your own file passed with
# `langbench generate --splits-file FILE`.
held_back_salt: langbench-held-back-1
splits:
  train:
    role: train
    datasets: [train]
    houses: train
    categories: training
    episodes: 150000
    instructions: spread
    # The paper's nine train template types, sampled alike (container variants count under the
    # move they extend).
    mix: &paper_mix
      move_from_to: 1
      move_to: 1
      move_off: 1
      move_two: 1
      swap: 1
      close: 1
      open: 1
      go_to: 1
      find: 1
  new_scenes:
    role: evaluation
    datasets: [train]
    houses: test
    categories: training
    instructions: disjoint_from_train
    mix: *paper_mix
  rephrasing:
    role: evaluation
    aggregate: paraphrastic_robustness
    datasets: [rephrasing]
    houses: test
    instructions: spread
    mix: *paper_mix
  referring_expressions:
    role: evaluation
    aggregate: paraphrastic_robustness
    datasets: [referring_expressions]
    houses: test
  spatial_relationships:
    role: evaluation
    aggregate: paraphrastic_robustness
    datasets: [spatial_relationships]
    houses: test
  context:
    role: evaluation
    aggregate: paraphrastic_robustness
    datasets: [context]
    houses: test
  irrelevant_text:
    role: evaluation
    aggregate: paraphrastic_robustness
    datasets: [irrelevant_text]
    houses: test
  multiple_rearrangements:
    role: evaluation
    aggregate: behavior_generalization
    datasets: [multiple_rearrangements]
    houses: test
  novel_objects:
    # The train split's single-object pick-and-place families, with held-out categories as the
    # objects: the object is the only new thing.
    role: evaluation
    aggregate: behavior_generalization
    datasets: [train]
    houses: test
    categories: heldout
    instructions: spread
    mix: {move_from_to: 1, move_to: 1, move_off: 0, move_two: 0, swap: 0, close: 0, open: 0, go_to: 0, find: 0}
  multiple_objects:
    role: evaluation
    aggregate: behavior_generalization
    datasets: [multiple_objects]
    houses: test
  conditional_instructions:
    role: evaluation
    aggregate: behavior_generalization
    datasets: [conditional_instructions]
    houses: test
