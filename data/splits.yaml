# The datasets langbench generates (paper Table 1). A split draws its templates from the
# families whose `dataset` is listed, its houses from a house set (train houses are never used
# by an evaluation split except Train itself), and its objects from a category set
# (training: the 28 training categories; heldout: the 5 Novel Objects categories; all).
# `instructions: disjoint_from_train` draws train-family instructions that the train split
# never uses (New Scenes). Add a split by adding an entry, in this file or in your own file
# passed with `langbench generate --splits-file FILE`.
splits:
  train:
    datasets: [train]
    houses: train
    categories: training
    episodes: 150000
    instructions: distinct
  new_scenes:
    datasets: [train]
    houses: test
    categories: training
    instructions: disjoint_from_train
  rephrasing:
    datasets: [rephrasing]
    houses: test
  referring_expressions:
    datasets: [referring_expressions]
    houses: test
  spatial_relationships:
    datasets: [spatial_relationships]
    houses: test
  context:
    datasets: [context]
    houses: test
  irrelevant_text:
    datasets: [irrelevant_text]
    houses: test
  multiple_rearrangements:
    datasets: [multiple_rearrangements]
    houses: test
  novel_objects:
    datasets: [novel_objects]
    houses: test
    categories: all
  multiple_objects:
    datasets: [multiple_objects]
    houses: test
  conditional_instructions:
    datasets: [conditional_instructions]
    houses: test
