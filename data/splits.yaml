# The datasets langbench generates. A split draws its templates from the families whose
# `dataset` is listed, its houses from a house set, and its objects from a category set
# (training: the 28 training categories; heldout: the 5 Novel Objects categories; all).
# Add a split by adding an entry; `langbench generate --split NAME` picks it up.
splits:
  train:
    datasets: [train]
    houses: train
    categories: training
    episodes: 150000
