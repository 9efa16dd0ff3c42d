# Finds every third-party library modalbench uses. Each one is a Debian 12
# package (scripts/install-deps.sh installs them all); a missing one stops
# configuration with the name of the package to install.

# modalbench_require(<found-var> <what> <debian-package>)
function(modalbench_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR
      "modalbench needs ${what}, which was not found. "
      "Install the Debian package '${package}' (apt-get install ${package}), "
      "or run scripts/install-deps.sh as root to install every dependency.")
  endif()
endfunction()

find_package(Eigen3 3.3 QUIET NO_MODULE)
modalbench_require(Eigen3_FOUND "Eigen 3" libeigen3-dev)

# Boost.Odeint and Boost.Math are header-only.
find_package(Boost 1.74 QUIET)
modalbench_require(Boost_FOUND "Boost (Odeint, Math)" libboost-dev)

find_package(fmt QUIET)
modalbench_require(fmt_FOUND "fmt" libfmt-dev)

find_package(nlohmann_json 3.10 QUIET)
modalbench_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

find_package(tomlplusplus 3 QUIET)
modalbench_require(tomlplusplus_FOUND "toml++" libtomlplusplus-dev)

find_package(CLI11 2 QUIET)
modalbench_require(CLI11_FOUND "CLI11" libcli11-dev)

# The report renders docs/model.md as model.html with md4c's HTML renderer;
# md4c-html.h is in libmd4c-dev, libmd4c-html0-dev holds md4c-html.pc.
find_package(PkgConfig QUIET)
modalbench_require(PKG_CONFIG_FOUND "pkg-config" pkg-config)
pkg_check_modules(MD4C_HTML QUIET IMPORTED_TARGET md4c-html)
modalbench_require(MD4C_HTML_FOUND "md4c's HTML renderer (pkg-config module md4c-html)"
  "libmd4c-html0-dev libmd4c-dev")

# modalbench report draws its figures with gnuplot, run as a program.
find_program(GNUPLOT_EXECUTABLE gnuplot)
modalbench_require(GNUPLOT_EXECUTABLE "gnuplot (modalbench report draws its figures with it)"
  gnuplot-nox)

if(MODALBENCH_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  modalbench_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
endif()

if(MODALBENCH_BUILD_TESTS)
  find_package(GTest QUIET)
  modalbench_require(GTest_FOUND "GoogleTest" libgtest-dev)
  # The report's test renders the page in headless Chromium.
  find_program(CHROMIUM_EXECUTABLE NAMES chromium chromium-browser)
  modalbench_require(CHROMIUM_EXECUTABLE "Chromium (the report's test renders its page)" chromium)
endif()
