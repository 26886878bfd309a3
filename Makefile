PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
DEMO   := data/datasets/demo

.PHONY: demo test install clean

$(BIN)/langbench: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,ray,planners,llm,export]'
	touch $@

install: $(BIN)/langbench

demo: install
	$(BIN)/langbench generate --split all --num-episodes 20 --out $(DEMO) --seed 0
	$(BIN)/langbench validate $(DEMO)
	$(BIN)/langbench stats $(DEMO)
	$(BIN)/langbench evaluate --agent explorer --data $(DEMO)

test: install
	$(BIN)/python -m pytest

clean:
	rm -rf $(VENV) $(DEMO)
