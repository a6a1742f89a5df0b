# The two commands of the README:
#   make demo   set everything up (idempotent) and run the demo system
#   make test   set everything up (idempotent) and run the whole test suite
VENV := .venv
DEMO ?= examples/systems/battery_patrol.yaml
DEMO_SECONDS ?= 8

.PHONY: setup demo test lint bench-quick clean

setup:
	@./scripts/setup.sh

demo: setup
	$(VENV)/bin/sugar validate $(DEMO)
	$(VENV)/bin/sugar run $(DEMO) --duration $(DEMO_SECONDS)

test: setup
	$(VENV)/bin/ruff check .
	@mkdir -p build && $(VENV)/bin/sugar test examples/scenarios --format junit -o build/scenarios.junit.xml && echo "example scenarios: passed (build/scenarios.junit.xml)"
	$(VENV)/bin/python -m pytest -n 2 --dist loadgroup -q

lint: setup
	$(VENV)/bin/ruff check .

bench-quick: setup
	$(VENV)/bin/python -m bench.run_all --quick

clean:
	rm -rf $(VENV) interfaces/sugarcoat_interfaces/build
