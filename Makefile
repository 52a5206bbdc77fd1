# The two commands a new user types: `make run` (the default job) and `make test` (the whole suite).
# Both first install any missing Debian package (tools/deps.sh), then configure and build into build/.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: all deps configure build run test clean

all: build

deps:
	@bash tools/deps.sh

# Configure once; later builds are incremental.
$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

configure: $(BUILD)/build.ninja

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

# The default job needs only the ftasim executable, not the test suites.
run: deps configure
	cmake --build $(BUILD) -j $(JOBS) --target ftasim
	./$(BUILD)/ftasim run scenarios/default.yaml --out out/default

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) out
