PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
DEMO   := data/datasets/demo
EXTRAS := test,ray,planners,llm,export,learn
TORCH  ?= 2.13.0

.PHONY: demo test install clean

$(BIN)/langbench: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet torch==$(TORCH)  # first, so that the learn extra never pulls a CUDA build
	$(BIN)/pip install --quiet -e '.[$(EXTRAS)]'
	touch $@

define PATH_ADVICE
@echo
@echo "langbench is installed in $(VENV) with every extra ($(EXTRAS)); it is not on your PATH yet."
@echo "Put it there for this shell:  source $(VENV)/bin/activate   (or run $(BIN)/langbench ...)"
endef

install: $(BIN)/langbench
	$(PATH_ADVICE)

demo: $(BIN)/langbench
	$(BIN)/langbench generate --split all --num-episodes 20 --out $(DEMO) --seed 0
	$(BIN)/langbench validate $(DEMO)
	$(BIN)/langbench stats $(DEMO)
	$(BIN)/langbench evaluate --agent explorer --data $(DEMO)
	$(PATH_ADVICE)

test: $(BIN)/langbench
	$(BIN)/python -m pytest

clean:
	rm -rf $(VENV) $(DEMO)
