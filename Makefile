# SPDX-License-Identifier: MIT
# shwave -- build, test, reproduce.  Needs only a C99 compiler and make.
#
#   make          build ./shwave
#   make run      reproduce the paper's results into out/
#   make test     build and run the test suite (ends with "N passed, M failed")
#   make bench    timings (medians of repeated runs) and method ratios
#   make validate FreeFEM against shwave on the Fig. 2 cells (needs freefem++)
#   make clean

CC      ?= cc
CFLAGS  ?= -std=c99 -pedantic -Wall -Wextra -O2
LDLIBS  ?= -lm

all: shwave

shwave: shwave.c shwave.h complex_lu.c
	$(CC) $(CFLAGS) -o $@ shwave.c $(LDLIBS)

test/test_shwave: $(wildcard test/test_*.c) shwave.c shwave.h complex_lu.c
	$(CC) $(CFLAGS) -o $@ test/test_shwave.c $(LDLIBS)

test: shwave test/test_shwave shared
	./test/test_shwave ./shwave

# The paper's results into out/.  The parts are independent and run two at a
# time, longest first (every output is written whole or not at all, and is the
# same bytes whatever the order).
RUN_PARTS = run-fig3-converged run-fig10-case2 run-fig9-case2 run-fig11-case2 run-fig10-case1 run-fig9-case1 run-fig11-case1 run-fig678-case2 run-fig678-case1 run-design run-fig4 run-fig3 run-tables-fig2 run-fig2-edge run-cbands-case2 run-cbands-case1 run-topo-rainbow run-cells

run: shwave
	@mkdir -p out
	@$(MAKE) --no-print-directory -j2 $(RUN_PARTS)
	@echo "wrote the paper's Tables 1-2 and Figs. 2-4, 6-11 (Figs. 2(a) and 3 also converged), and one rainbow design, into out/ (see README)"

run-tables-fig2: shwave
	./shwave table --k 1 --d 0.002 --w 0.002 --nmax 6 --nhigh 40 --quiet --out out/table1.csv
	./shwave table --k 1 --d 0.008 --w 0.005 --nmax 6 --nhigh 40 --quiet --out out/table2.csv
	./shwave bands --kpts 51 --d 0.002 --w 0.002 --quiet --out out/fig2a_bands.csv --svg out/fig2a_bands.svg
	./shwave bands --kpts 51 --d 0.002 --w 0.005 --quiet --out out/fig2b_bands.csv --svg out/fig2b_bands.svg
	./shwave bands --kpts 51 --d 0.006 --w 0.005 --quiet --out out/fig2c_bands.csv --svg out/fig2c_bands.svg
	./shwave gaps --kpts 51 --d 0.002 --w 0.002 --human --out out/fig2a_gaps.txt
	./shwave gaps --kpts 51 --d 0.002 --w 0.005 --human --out out/fig2b_gaps.txt
	./shwave gaps --kpts 51 --d 0.006 --w 0.005 --human --out out/fig2c_gaps.txt
	./shwave mode --k 1 --band 1 --d 0.002 --w 0.002 --vtk out/fig2a_mode_gap1_lower.vtk --csv out/fig2a_mode_gap1_lower.csv --svg out/fig2a_mode_gap1_lower.svg > out/fig2a_mode_gap1_lower.txt
	./shwave mode --k 1 --band 2 --d 0.002 --w 0.002 --vtk out/fig2a_mode_gap1_upper.vtk --csv out/fig2a_mode_gap1_upper.csv --svg out/fig2a_mode_gap1_upper.svg > out/fig2a_mode_gap1_upper.txt

# Issue 15: the converged band diagram (corner-exact basis, every root to 1e-7)
# over the paper's N = 3 (data/fig2a_bands.csv, the golden of run-tables-fig2),
# and the error against the number of unknowns for both bases.
run-fig2-edge: shwave
	./shwave bands --converge --kpts 51 --d 0.002 --w 0.002 --quiet --out out/fig2a_bands_converged.csv --svg out/fig2a_bands_converged.svg --overlay data/fig2a_bands.csv
	./shwave convergence --k 1 --band 1 --d 0.002 --w 0.002 --quiet --out out/convergence_fig2a.csv --svg out/convergence_fig2a.svg

# Issue 19: general cells (data/cells/): a glide-symmetric cell (its bands
# stick together in equal pairs at kl = pi, circled), soft epoxy stubs (a
# local-resonance gap near the stubs' quarter-wave frequency, below the first
# Bragg gap) and a dimer cell (two stubs per face); their gaps as text.
run-cells: shwave
	./shwave bands --cell data/cells/glide.csv --converge --tol 1e-7 --kpts 41 --quiet --out out/cells_glide_bands.csv --svg out/cells_glide_bands.svg
	./shwave bands --cell data/cells/soft.csv --converge --tol 1e-7 --kpts 41 --fmax 200e3 --quiet --out out/cells_soft_bands.csv --svg out/cells_soft_bands.svg
	./shwave bands --cell data/cells/dimer.csv --converge --tol 1e-7 --kpts 41 --quiet --out out/cells_dimer_bands.csv --svg out/cells_dimer_bands.svg
	./shwave gaps --cell data/cells/glide.csv --converge --tol 1e-7 --kpts 41 --human --out out/cells_glide_gaps.txt
	./shwave gaps --cell data/cells/soft.csv --converge --tol 1e-7 --kpts 41 --fmax 200e3 --human --out out/cells_soft_gaps.txt
	./shwave gaps --cell data/cells/dimer.csv --converge --tol 1e-7 --kpts 41 --human --out out/cells_dimer_gaps.txt

run-fig3: shwave
	./shwave sweep --param d --from 0 --to 0.008 --steps 81 --kpts 41 --w 0.005 --quiet --out out/fig3_gaps_vs_d.csv --svg out/fig3_gaps_vs_d.svg

# Issue 22: Fig. 3 converged (corner-exact basis, every gap edge to 1e-7 with
# its error estimate), beside the paper's N = 3 of run-fig3.  (Fig. 4's
# narrow stubs, w <= 0.05 l, do not converge by 32 mouth functions: README.)
run-fig3-converged: shwave
	./shwave sweep --converge --param d --from 0 --to 0.008 --steps 81 --kpts 41 --w 0.005 --quiet --out out/fig3_gaps_vs_d_converged.csv --svg out/fig3_gaps_vs_d_converged.svg

run-fig4: shwave
	./shwave sweep --param w --from 0 --to 0.01 --steps 101 --kpts 41 --d 0.005 --quiet --out out/fig4_gaps_vs_w.csv --svg out/fig4_gaps_vs_w.svg

run-fig678-case1: shwave
	./shwave graded --case 1 --quiet --out out/fig6_case1_response.csv --svg out/fig6_case1_response.svg
	./shwave graded --case 1 --field 80e3 --csv out/fig7_case1_80kHz.csv --svg out/fig7_case1_80kHz.svg --vtk out/fig7_case1_80kHz.vtk
	./shwave graded --case 1 --field 120e3 --csv out/fig7_case1_120kHz.csv --svg out/fig7_case1_120kHz.svg
	./shwave graded --case 1 --quiet --stop out/fig8_case1_stop.csv --svg out/fig8_case1_stop.svg

run-fig678-case2: shwave
	./shwave graded --case 2 --quiet --out out/fig6_case2_response.csv --svg out/fig6_case2_response.svg
	./shwave graded --case 2 --field 80e3 --csv out/fig7_case2_80kHz.csv --svg out/fig7_case2_80kHz.svg
	./shwave graded --case 2 --field 120e3 --csv out/fig7_case2_120kHz.csv --svg out/fig7_case2_120kHz.svg
	./shwave graded --case 2 --quiet --stop out/fig8_case2_stop.csv --svg out/fig8_case2_stop.svg

# Issue 11: one worked rainbow design (the residual line goes to a file).
run-design: shwave
	./shwave design --linear 80e3:0.70,120e3:0.30 --grade d --w 0.005 --quiet --out out/design_linear.csv --stubs-out out/design_linear_stubs.csv --svg out/design_linear.svg 2> out/design_linear_residual.txt

run-fig9-case1: shwave
	./shwave pulse --case 1 --f0 80e3 --receivers 0.4 --tmax 2e-3 --quiet --out out/fig9_case1_pulse.csv --svg out/fig9_case1_pulse.svg

run-fig10-case1: shwave
	./shwave pulse --case 1 --f0 80e3 --snapshots 1.0e-3,1.45e-3 --tmax 1.5e-3 --quiet --out out/fig10_case1_snapshots.csv --svg out/fig10_case1_snapshots.svg

run-fig9-case2: shwave
	./shwave pulse --case 2 --f0 100e3 --receivers 0.1 --tmax 2e-3 --quiet --out out/fig9_case2_pulse.csv --svg out/fig9_case2_pulse.svg

run-fig10-case2: shwave
	./shwave pulse --case 2 --f0 100e3 --snapshots 1.0e-3,1.45e-3 --tmax 1.5e-3 --quiet --out out/fig10_case2_snapshots.csv --svg out/fig10_case2_snapshots.svg

run-fig11-case1: shwave
	./shwave cg --case 1 --freqs 60e3,80e3,100e3 --quiet --out out/fig11_case1_cg.csv --svg out/fig11_case1_cg.svg

run-fig11-case2: shwave
	./shwave cg --case 2 --freqs 60e3,80e3,100e3 --quiet --out out/fig11_case2_cg.csv --svg out/fig11_case2_cg.svg

# Issue 10: the complex band map Im k(f, x2) of the local cells, and the absorbed
# fraction A = 1 - R - T with loss E = 1e-3 and 1e-2 (M0 = 8, extrapolated from 8
# and 16: |dA| < 1e-3 against the default; about 1.7 s of CPU per case).
run-cbands-case1: shwave
	./shwave cbands --case 1 --M0 8 --fmin 20e3 --fmax 200e3 --df 2e3 --quiet --out out/cbands_case1_map.csv --svg out/cbands_case1_map.svg
	./shwave graded --case 1 --M0 8 --eta 1e-3 --fmin 20e3 --fmax 200e3 --df 2e3 --receivers 0.2,0.4 --quiet --out out/loss_case1_eta1e-3.csv --svg out/loss_case1_eta1e-3.svg
	./shwave graded --case 1 --M0 8 --eta 1e-2 --fmin 20e3 --fmax 200e3 --df 2e3 --receivers 0.2,0.4 --quiet --out out/loss_case1_eta1e-2.csv --svg out/loss_case1_eta1e-2.svg
	./shwave cbands --M0 8 --fmin 10e3 --fmax 300e3 --df 2e3 --modes 4 --quiet --out out/cbands_fig2a.csv --svg out/cbands_fig2a.svg

# Issue 25 item 3: the topological rainbow, |u|(x2, f) of data/plates/topo_rainbow.csv (three
# graded dimer modules: each interface state at its own place), beside Case 1's plain one.
run-topo-rainbow: shwave
	./shwave graded --stubs data/plates/topo_rainbow.csv --fmin 125e3 --fmax 158e3 --df 0.5e3 --quiet --map out/topo_rainbow_map.csv --svg out/topo_rainbow_map.svg
	./shwave graded --case 1 --fmin 40e3 --fmax 160e3 --df 2e3 --quiet --map out/case1_rainbow_map.csv --svg out/case1_rainbow_map.svg

run-cbands-case2: shwave
	./shwave cbands --case 2 --M0 8 --fmin 20e3 --fmax 200e3 --df 2e3 --quiet --out out/cbands_case2_map.csv --svg out/cbands_case2_map.svg
	./shwave graded --case 2 --M0 8 --eta 1e-3 --fmin 20e3 --fmax 200e3 --df 2e3 --receivers 0.2,0.4 --quiet --out out/loss_case2_eta1e-3.csv --svg out/loss_case2_eta1e-3.svg
	./shwave graded --case 2 --M0 8 --eta 1e-2 --fmin 20e3 --fmax 200e3 --df 2e3 --receivers 0.2,0.4 --quiet --out out/loss_case2_eta1e-2.csv --svg out/loss_case2_eta1e-2.svg

# Regenerates the golden files of data/ (review the diff before committing).
golden: shwave
	CC='$(CC)' CFLAGS='$(CFLAGS)' ./test/make_golden.sh

# The paper's Fig. 2 check with an independent FEM (needs freefem++; skips without it).
validate: shwave
	./test/fem/validate.sh

# Timings: medians of repeated runs, and ratios between methods (test/bench.sh).
bench: shwave
	CC='$(CC)' CFLAGS='$(CFLAGS)' ./test/bench.sh

clean:
	rm -f shwave test/test_shwave
	rm -rf out

.PHONY: all test run $(RUN_PARTS) golden bench validate clean lib install uninstall install-test check-sanitize check-compilers check-valgrind fuzz fuzz-smoke check-ci check-program check-readme check-ports docs reading-map distclean FORCE

# ---- packaging, sanitizers, fuzzing (begin) ----
#   make lib                libshwave.a: shwave.c with -DSHW_NO_MAIN (Books I-II, Parts 1-15)
#   make install            PREFIX=/usr/local, DESTDIR: bin/shwave, include/shwave.h,
#                           lib/libshwave.a, lib/libshwave.so.X.Y.Z with its links .so.X
#                           and .so, share/man/man1/shwave.1, lib/pkgconfig/shwave.pc
#   make uninstall          removes those eight files
#   make install-test       test/install_test.sh: installs into a temporary prefix and
#                           builds and runs test/example.c and the examples against it
#   make check-sanitize     the suite built with ASan + UBSan (clang, else gcc)
#   make check-compilers    the suite built by gcc -O0, gcc -O2, clang -O0, clang -O2
#   make check-valgrind     memcheck on the runner's fast tests and on short command lines
#   make fuzz               libFuzzer targets test/fuzz/fuzz_*.c, FUZZ_SECONDS (60) each
#   make fuzz-smoke         the same for 10 s each (CI)
#   make check-ports        test/check_ports.sh: tcc, musl-gcc, the C99 fallback
#                           (-DSHW_POSIX=0) and mingw-w64 (under wine): warning-free
#                           builds, golden files, the hostile set (skips a missing tool)
#   make check-ci           check-sanitize, check-valgrind, check-compilers (-O2 only),
#                           fuzz-smoke, install-test, check-threads, check-program, check-ports: the CI set
#   make check-program      Book III of shwave.c built alone (-DSHW_PROGRAM_ONLY) against the library
#   make distclean          clean, and the build/ directory and libshwave.a
# The checks build into build/ (their own ./shwave and runner, never the tree's) and
# run the suite in a private directory there, so they don't collide with `make test`.
PREFIX       ?= /usr/local
DESTDIR      ?=
BINDIR       ?= $(PREFIX)/bin
INCLUDEDIR   ?= $(PREFIX)/include
LIBDIR       ?= $(PREFIX)/lib
MANDIR       ?= $(PREFIX)/share/man
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
INSTALL      ?= install
LIB_CFLAGS   ?= -fPIC
FUZZ_SECONDS ?= 60
SHW_VERSION_STRING = $(shell sed -n 's/^\#define SHW_VERSION "\(.*\)"/\1/p' shwave.h)

build/.gitignore:
	@mkdir -p build
	@echo '*' > $@

lib: libshwave.a

libshwave.a: shwave.c shwave.h complex_lu.c | build/.gitignore
	$(CC) $(CFLAGS) $(LIB_CFLAGS) -DSHW_NO_MAIN -c -o build/libshwave.o shwave.c
	rm -f $@
	$(AR) rcs $@ build/libshwave.o

build/shwave.pc: shwave.pc.in shwave.h FORCE | build/.gitignore
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@LIBDIR@|$(patsubst $(PREFIX)/%,$${prefix}/%,$(LIBDIR))|g' \
	    -e 's|@INCLUDEDIR@|$(patsubst $(PREFIX)/%,$${prefix}/%,$(INCLUDEDIR))|g' \
	    -e 's|@VERSION@|$(SHW_VERSION_STRING)|g' shwave.pc.in > $@

install: shwave libshwave.a shared shwave.1 build/shwave.pc
	$(INSTALL) -d '$(DESTDIR)$(BINDIR)' '$(DESTDIR)$(INCLUDEDIR)' '$(DESTDIR)$(LIBDIR)' \
	    '$(DESTDIR)$(MANDIR)/man1' '$(DESTDIR)$(PKGCONFIGDIR)'
	$(INSTALL) -m 755 shwave '$(DESTDIR)$(BINDIR)/shwave'
	$(INSTALL) -m 644 shwave.h '$(DESTDIR)$(INCLUDEDIR)/shwave.h'
	$(INSTALL) -m 644 libshwave.a '$(DESTDIR)$(LIBDIR)/libshwave.a'
	$(INSTALL) -m 755 $(SHW_SO_REAL) '$(DESTDIR)$(LIBDIR)/$(SHW_SO_REAL)'
	ln -sf $(SHW_SO_REAL) '$(DESTDIR)$(LIBDIR)/$(SHW_SONAME)'
	ln -sf $(SHW_SONAME) '$(DESTDIR)$(LIBDIR)/libshwave.so'
	$(INSTALL) -m 644 shwave.1 '$(DESTDIR)$(MANDIR)/man1/shwave.1'
	$(INSTALL) -m 644 build/shwave.pc '$(DESTDIR)$(PKGCONFIGDIR)/shwave.pc'

uninstall:
	rm -f '$(DESTDIR)$(BINDIR)/shwave' '$(DESTDIR)$(INCLUDEDIR)/shwave.h' \
	    '$(DESTDIR)$(LIBDIR)/libshwave.a' '$(DESTDIR)$(MANDIR)/man1/shwave.1' \
	    '$(DESTDIR)$(LIBDIR)/$(SHW_SO_REAL)' '$(DESTDIR)$(LIBDIR)/$(SHW_SONAME)' '$(DESTDIR)$(LIBDIR)/libshwave.so' \
	    '$(DESTDIR)$(PKGCONFIGDIR)/shwave.pc'

install-test:
	./test/install_test.sh

check-sanitize:
	./test/check_sanitize.sh

check-compilers:
	./test/check_compilers.sh

check-valgrind:
	./test/check_valgrind.sh

fuzz:
	./test/fuzz/run_fuzz.sh $(FUZZ_SECONDS)

fuzz-smoke:
	./test/fuzz/run_fuzz.sh 10

check-ci:
	./test/check_ci.sh

# README.md executed: every shell example runs, every output it shows is
# compared (test/check_readme.sh); every command's --help default is the one
# it uses (test/check_help.sh --defaults).  Part of check-ci; several minutes.
check-readme: shwave
	./test/check_readme.sh
	./test/check_help.sh --defaults
check-ports:
	./test/check_ports.sh

# Book III (the program) against shwave.h alone (issue 21): test/check_program.sh.
check-program:
	CC='$(CC)' CFLAGS='$(CFLAGS)' ./test/check_program.sh

# The README's flag table and shwave.1's OPTIONS from the program's flag table
# (./shwave --help=markdown, --help=man); make test fails while they differ.
docs: shwave
	./test/make_docs.sh

# The reading map's line counts at the top of shwave.c, from the Part banners.
reading-map:
	./test/reading_map.sh shwave.c

distclean: clean
	rm -rf build libshwave.a libshwave.so libshwave.so.*

FORCE:
# ---- packaging, sanitizers, fuzzing (end) ----

# ---- shared library, examples, golden files (issue 12, begin) ----
#   make shared        libshwave.so.MAJOR.MINOR.PATCH (soname libshwave.so.MAJOR)
#                      and the links libshwave.so.MAJOR, libshwave.so; exports
#                      only the shw_ functions (version script shwave.map)
#   make examples      test/examples.sh: the header's example, the README's C,
#                      C++ and Python (ctypes) programs, built and run against
#                      the tree's shared library (make test runs it)
#   make golden-check  test/make_golden.sh --check: regenerates every file of
#                      data/ into a temporary directory, fails on any byte change
#                      (make test runs it; `make golden` regenerates for real)
#   make check-threads test/check_threads.sh: the library from four threads at once
#                      = one after the other, under ThreadSanitizer (check-ci runs it)
SHW_VERSION_MAJOR = $(shell sed -n 's/^\#define SHW_VERSION_MAJOR \([0-9]*\).*/\1/p' shwave.h)
SHW_SONAME   = libshwave.so.$(SHW_VERSION_MAJOR)
SHW_SO_REAL  = libshwave.so.$(SHW_VERSION_STRING)
SO_LDFLAGS  ?= -shared -Wl,-soname,$(SHW_SONAME) -Wl,--version-script=shwave.map

shared: $(SHW_SO_REAL)

$(SHW_SO_REAL): shwave.c shwave.h complex_lu.c shwave.map
	$(CC) $(CFLAGS) $(LIB_CFLAGS) -DSHW_NO_MAIN $(SO_LDFLAGS) -o $@ shwave.c $(LDLIBS)
	ln -sf $@ $(SHW_SONAME)
	ln -sf $(SHW_SONAME) libshwave.so

examples: $(SHW_SO_REAL)
	./test/examples.sh

golden-check: shwave
	./test/make_golden.sh --check

check-threads:
	./test/check_threads.sh

.PHONY: shared examples golden-check check-threads
# ---- shared library, examples, golden files (issue 12, end) ----
