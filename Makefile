# The two commands a new user types: `make run` (the default job) and `make test` (the whole suite).
# Both first install any missing Debian package (tools/deps.sh), then configure and build into build/.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: all deps configure build run test sanitize clean

all: build

deps:
	@bash tools/deps.sh

# Configure once; later builds are incremental.
$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

configure: $(BUILD)/build.ninja

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

# The default job needs only the ftasim executable, not the test suites: sixteen Tetracopters
# scattered on a field plan and fly their own self-assembly into a 2-assembly, and its replay is
# rendered offscreen (EGL; Mesa's llvmpipe here) to a poster frame and an MP4 (a numbered PNG
# sequence where ffmpeg is missing). The poster is the run's last capture (the last 1-assembly
# pulled into its three ports), whenever that came.
RUN_OUT ?= out/self_assembly_level2
run: deps configure
	cmake --build $(BUILD) -j $(JOBS) --target ftasim
	./$(BUILD)/ftasim run scenarios/self_assembly_level2.yaml --out $(RUN_OUT)
	./$(BUILD)/ftasim render $(RUN_OUT)/replay.ftr --out $(RUN_OUT)/poster.png --at-event capture:last --legend
	@if command -v ffmpeg >/dev/null 2>&1; then \
	  ./$(BUILD)/ftasim render $(RUN_OUT)/replay.ftr --out $(RUN_OUT)/replay.mp4; \
	else \
	  rm -rf $(RUN_OUT)/frames && ./$(BUILD)/ftasim render $(RUN_OUT)/replay.ftr --out $(RUN_OUT)/frames/; \
	fi

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer, built into its own folder
# (never build/). Any report fails the test that caused it: UBSan does not recover, ASan aborts.
# alloc_dealloc_mismatch=0: GCC 12's libstdc++ frees std::stable_sort's temporary buffer in a way
# ASan reports as "operator new vs free" (assembly/truss.cpp's sort); every other check stays on.
SANITIZE_BUILD ?= build-sanitize
SANITIZE_FLAGS = -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
sanitize: deps
	cmake -S . -B $(SANITIZE_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)"
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	cd $(SANITIZE_BUILD) && \
	  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:alloc_dealloc_mismatch=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) $(SANITIZE_BUILD) out
