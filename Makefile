# The front door: `make demo`, `make test`, `make bench`. Each installs what is missing
# (scripts/setup), configures with CMake and builds first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_ARGS ?=
SOURCES = $(shell git ls-files '*.h' '*.cpp' 2>/dev/null)

.PHONY: all setup configure build demo test bench format format-check tsan asan fuzz install clean

all: build

setup:
	@scripts/setup

configure: setup
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) > /dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The closed-loop visuo-tactile manipulation experiment, live (30 s at 250 Hz), its twist
# published over DDS as geometry_msgs/TwistStamped on rt/vtp/twist, and shown live: the
# page at http://127.0.0.1:8765/ (Foxglove: ws://127.0.0.1:8765), docs/view.md.
DEMO_SECONDS ?= 30
DEMO_VIEW ?= 127.0.0.1:8765
demo: build
	$(BUILD)/apps/vtpipe/vtpipe run graphs/seed_visuotactile_manipulation.yaml \
	  --set clock=realtime --duration $(DEMO_SECONDS) --view $(DEMO_VIEW)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) --timeout 300

bench: build
	@cmake --build $(BUILD) --target run_benchmarks

# The runtime's concurrency tests (ctest label "concurrency") under ThreadSanitizer.
tsan: setup
	@cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVTP_SANITIZE=thread \
	  -DVTP_BUILD_BENCH=OFF > /dev/null
	@cmake --build build-tsan -j $(JOBS) --target concurrency_tests
	TSAN_OPTIONS=halt_on_error=1 ctest --test-dir build-tsan -L concurrency --output-on-failure -j $(JOBS)

# Every test under AddressSanitizer and UndefinedBehaviorSanitizer. Fast DDS 2.9 itself
# deletes its statistics writer through the wrong type (~RTPSWriter), so every process that
# makes a participant (vtpipe run/echo in the DDS tests too) runs with that one check off.
# OpenCV's gPhoto2 backend probes USB cameras (libgphoto2, libusb) whenever VideoCapture
# opens a path and never frees what it found; it is off here so LeakSanitizer sees ours.
# The project's libraries are shared here: linked statically, each of the ~110 test
# programs would carry its own copy of every instrumented library with its debug info
# (~200 MB each, 26 GB in all, more than CI's disk had to spare).
asan: setup
	@cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUILD_SHARED_LIBS=ON \
	  -DVTP_SANITIZE=address,undefined -DVTP_BUILD_BENCH=OFF > /dev/null
	@cmake --build build-asan -j $(JOBS)
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=new_delete_type_mismatch=0 \
	  OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0 ctest --test-dir build-asan --output-on-failure -j $(JOBS)

# Under libFuzzer (clang), ~60 s each: the .vtlog reader from a seed corpus the seeds tool
# writes, and the graph and calibration file parsers from the graphs and shared data.
FUZZ_SECONDS ?= 60
fuzz: setup
	@cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DVTP_BUILD_BENCH=OFF > /dev/null
	@cmake --build build-fuzz -j $(JOBS) --target vtlog_reader_fuzz vtlog_fuzz_seeds config_fuzz
	@mkdir -p build-fuzz/corpus/vtlog build-fuzz/corpus/config
	build-fuzz/tests/fuzz/vtlog_fuzz_seeds build-fuzz/corpus/vtlog
	build-fuzz/tests/fuzz/vtlog_reader_fuzz -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=1024 \
	  -max_len=65536 build-fuzz/corpus/vtlog
	cp graphs/*.yaml tests/fuzz/seeds/*.yaml build-fuzz/corpus/config/
	-cp ../shared/data/tactile-pwl-calib/*.yaml build-fuzz/corpus/config/ 2>/dev/null
	build-fuzz/tests/fuzz/config_fuzz -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=2048 \
	  -max_len=16384 -timeout=10 -dict=tests/fuzz/config.dict build-fuzz/corpus/config

format:
	clang-format -i $(SOURCES)

format-check:
	@clang-format --dry-run --Werror $(SOURCES) && echo "format: all sources formatted"

install: build
	cmake --install $(BUILD) --prefix $(or $(PREFIX),/usr/local)

clean:
	rm -rf $(BUILD) build-tsan build-asan build-fuzz
