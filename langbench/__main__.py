"""`python -m langbench` runs the command line."""

from langbench.cli import main

main()
