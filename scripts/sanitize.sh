#!/usr/bin/env bash
# scripts/sanitize.sh address|thread: builds strider with sanitizers and runs tests under them;
# non-zero on any failing test or any sanitizer report.
#   address  AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer, in build-asan:
#            the whole suite, less the exclusions below.
#   thread   ThreadSanitizer, in build-tsan: the tests labelled `threads` (tests/CMakeLists.txt),
#            those that run threads in one process or start a striderd.
# Every test that starts a striderd starts the one of its own build directory, so sanitized too.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
mode=$1

case $mode in
  address)
    build=build-asan
    sanitize=address,undefined
    # -O0: gcc takes three times as long over -O1 with these two, and the suite still runs in minutes.
    optimize="-O0 -g1"
    targets=(all)
    # Nothing is left out. tests/no_allocation_test.cpp replaces operator new with malloc, which
    # AddressSanitizer still checks; the dense search of limb_ik_unreachable_test.cpp and the Node
    # and Chromium tests (which run the sanitized strider and striderd) take seconds, not minutes.
    ctest_args=()
    ;;
  thread)
    build=build-tsan
    sanitize=thread
    # -O1: ThreadSanitizer slows programs most, and costs the compiler least.
    optimize="-O1 -g1"
    # Only the programs that the `threads` tests run, and all that `cmake --install` installs.
    targets=(protocol_tests striderd_tests client_tests replicas_tests striderd strider strider-load strider_client
             pose_request game_server strider_viewer viewer_test_browser_driver)
    ctest_args=(-L '^threads$')
    ;;
  *) echo "usage: scripts/sanitize.sh address|thread" >&2; exit 2 ;;
esac

# Each report goes to a file of its own, REPORTS/KIND.PID, as well as stopping its program: so that
# a report from a striderd that a test starts, which the test may not see, fails the run too.
reports=$PWD/$build/sanitizer-reports
rm -rf "$reports" && mkdir -p "$reports"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:log_path=$reports/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$reports/ubsan"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:log_path=$reports/tsan"

# Line tables (-g1) for the reports' stacks, which is all they print, at less cost to the build than
# full debug information; assertions stay on.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$optimize" \
  -DSTRIDER_BUILD_TESTS=ON -DSTRIDER_SANITIZE="$sanitize"
# The sanitizers' shadow memory wants fixed ranges of the address space, which address space layout
# randomisation with many bits (vm.mmap_rnd_bits above 28, as newer kernels set it) can take:
# ThreadSanitizer then dies with "unexpected memory mapping". `setarch -R` turns randomisation off
# for the build (which runs the tests to list them) and ctest, and every process they start.
setarch -R cmake --build "$build" --parallel "$(nproc)" --target "${targets[@]}"
# A test that fails is run again, up to twice: the sanitized programs run several times slower, and
# the tests that count a stream's frames on the clock may then see a late tick drop one. A report
# fails the run whatever attempt it came from, and the normal phase of scripts/test.sh holds every
# test to one attempt.
failed=0
setarch -R ctest --test-dir "$build" --output-on-failure --parallel "$(nproc)" --timeout 300 \
  --repeat until-pass:3 "${ctest_args[@]}" || failed=1

# UndefinedBehaviorSanitizer built with AddressSanitizer writes to stderr whatever log_path says
# (gcc 12): its reports are found in the tests' output, which ctest keeps, passing tests' too.
if grep -E -A16 ': runtime error: |ERROR: (Address|Leak)Sanitizer|WARNING: ThreadSanitizer' \
     "$build/Testing/Temporary/LastTest.log" >"$reports/in-test-output"; then
  echo "scripts/sanitize.sh $mode: reports in the tests' output" >&2
else
  rm "$reports/in-test-output"
fi
if compgen -G "$reports/*" >/dev/null; then
  cat "$reports"/*
  echo "scripts/sanitize.sh $mode: sanitizer reports, kept in $reports" >&2
  failed=1
fi
exit "$failed"
