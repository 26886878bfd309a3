PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
DEMO   := data/datasets/demo

.PHONY: demo test install clean

$(BIN)/langbench: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,ray,planners]'
	touch $@

install: $(BIN)/langbench

demo: install
	$(BIN)/langbench generate --split train --num-episodes 200 --shard-size 100 --out $(DEMO) --seed 0
	$(BIN)/langbench validate $(DEMO)/train
	$(BIN)/langbench stats $(DEMO)/train

test: install
	$(BIN)/python -m pytest

clean:
	rm -rf $(VENV) $(DEMO)
