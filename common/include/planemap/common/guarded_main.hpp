#pragma once
// The body of every program's main(): runs the program and turns any exception left
// (std::bad_alloc included) into one error line through the program's own `fail`, which
// prints it and returns the non-zero exit code.
#include <exception>
#include <new>

namespace planemap {

template <class Run, class Fail>
int guardedMain(Run run, Fail fail, int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    return fail("out of memory");
  } catch (const std::exception& e) {
    return fail(e.what());
  } catch (...) {
    return fail("unknown failure");
  }
}

}  // namespace planemap
