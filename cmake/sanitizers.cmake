# VIO_SANITIZE (e.g. "address,undefined" or "thread"): compile and link flags for every target added
# after this file is included, i.e. all of this project's libraries, tools and tests. Third-party
# libraries (Ceres, OpenCV, ...) come from Debian and are not instrumented: ASan and UBSan still see
# every access our code makes; TSan does not see their internal threads (see README).
if(VIO_SANITIZE)
  string(REPLACE "," ";" vio_sanitizers "${VIO_SANITIZE}")
  foreach(s ${vio_sanitizers})
    if(NOT s MATCHES "^(address|undefined|thread|leak)$")
      message(FATAL_ERROR "VIO_SANITIZE: unknown sanitizer '${s}' (address, undefined, thread, leak)")
    endif()
  endforeach()
  if("thread" IN_LIST vio_sanitizers AND "address" IN_LIST vio_sanitizers)
    message(FATAL_ERROR "VIO_SANITIZE: thread and address cannot be combined")
  endif()
  set(vio_sanitize_flags -fsanitize=${VIO_SANITIZE} -fno-omit-frame-pointer)
  if("undefined" IN_LIST vio_sanitizers)
    # A UBSan finding aborts the process, so the test that triggered it fails.
    list(APPEND vio_sanitize_flags -fno-sanitize-recover=all)
  endif()
  add_compile_options(${vio_sanitize_flags})
  add_link_options(${vio_sanitize_flags})
  message(STATUS "vio: sanitizers ${VIO_SANITIZE}")
endif()

# VIO_FUZZ: every target gets libFuzzer's coverage instrumentation (the harnesses link libFuzzer
# itself, test/fuzz/CMakeLists.txt). Meant with VIO_SANITIZE=address,undefined (scripts/fuzz.sh).
if(VIO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VIO_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
