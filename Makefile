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

# The default job needs only the ftasim executable, not the test suites: four Tetracopters dock
# in flight into a 1-assembly, and its replay is rendered offscreen (EGL; Mesa's llvmpipe here) to
# a poster frame and an MP4 (a numbered PNG sequence where ffmpeg is missing). The poster is at
# 19.3 s: the fourth module captured at its three ports, 0.7 s before it latches.
RUN_OUT ?= out/dock_level1
run: deps configure
	cmake --build $(BUILD) -j $(JOBS) --target ftasim
	./$(BUILD)/ftasim run scenarios/dock_level1.yaml --out $(RUN_OUT)
	./$(BUILD)/ftasim render $(RUN_OUT)/replay.ftr --out $(RUN_OUT)/poster.png --time 19.3 --legend
	@if command -v ffmpeg >/dev/null 2>&1; then \
	  ./$(BUILD)/ftasim render $(RUN_OUT)/replay.ftr --out $(RUN_OUT)/replay.mp4; \
	else \
	  rm -rf $(RUN_OUT)/frames && ./$(BUILD)/ftasim render $(RUN_OUT)/replay.ftr --out $(RUN_OUT)/frames/; \
	fi

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) out
