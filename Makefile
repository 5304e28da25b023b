# shwave -- build, test, reproduce.  Needs only a C99 compiler and make.
#
#   make          build ./shwave
#   make run      reproduce the paper's results into out/
#   make test     build and run the test suite (ends with "N passed, M failed")
#   make bench    timings (medians of repeated runs) and method ratios
#   make clean

CC      ?= cc
CFLAGS  ?= -std=c99 -pedantic -Wall -Wextra -O2
LDLIBS  ?= -lm

all: shwave

shwave: shwave.c shwave.h complex_lu.c
	$(CC) $(CFLAGS) -o $@ shwave.c $(LDLIBS)

test/test_shwave: test/test_shwave.c shwave.c shwave.h complex_lu.c
	$(CC) $(CFLAGS) -o $@ test/test_shwave.c $(LDLIBS)

test: shwave test/test_shwave
	./test/test_shwave ./shwave

# The paper's results.  Each output is written whole or not at all.
run: shwave
	@mkdir -p out
	./shwave table --k 1 --d 0.002 --w 0.002 --nmax 6 --nhigh 40 --quiet --out out/table1.csv
	./shwave table --k 1 --d 0.008 --w 0.005 --nmax 6 --nhigh 40 --quiet --out out/table2.csv
	./shwave bands --kpts 51 --d 0.002 --w 0.002 --quiet --out out/fig2a_bands.csv --svg out/fig2a_bands.svg
	./shwave bands --kpts 51 --d 0.002 --w 0.005 --quiet --out out/fig2b_bands.csv --svg out/fig2b_bands.svg
	./shwave bands --kpts 51 --d 0.006 --w 0.005 --quiet --out out/fig2c_bands.csv --svg out/fig2c_bands.svg
	./shwave gaps --kpts 51 --d 0.002 --w 0.002 --human --out out/fig2a_gaps.txt
	./shwave gaps --kpts 51 --d 0.002 --w 0.005 --human --out out/fig2b_gaps.txt
	./shwave gaps --kpts 51 --d 0.006 --w 0.005 --human --out out/fig2c_gaps.txt
	./shwave sweep --param d --from 0 --to 0.008 --steps 81 --w 0.005 --quiet --out out/fig3_gaps_vs_d.csv --svg out/fig3_gaps_vs_d.svg
	./shwave sweep --param w --from 0 --to 0.01 --steps 101 --d 0.005 --quiet --out out/fig4_gaps_vs_w.csv --svg out/fig4_gaps_vs_w.svg
	./shwave mode --k 1 --band 1 --d 0.002 --w 0.002 --vtk out/fig2a_mode_gap1_lower.vtk --csv out/fig2a_mode_gap1_lower.csv --svg out/fig2a_mode_gap1_lower.svg > out/fig2a_mode_gap1_lower.txt
	./shwave mode --k 1 --band 2 --d 0.002 --w 0.002 --vtk out/fig2a_mode_gap1_upper.vtk --csv out/fig2a_mode_gap1_upper.csv --svg out/fig2a_mode_gap1_upper.svg > out/fig2a_mode_gap1_upper.txt
	@echo "wrote the paper's Tables 1-2 and Figs. 2-4 into out/ (see README, 'What make run makes')"

# Regenerates the golden files of data/ (review the diff before committing).
golden: shwave
	./test/make_golden.sh

# Timings: medians of repeated runs, and ratios between methods (test/bench.sh).
bench: shwave
	./test/bench.sh

clean:
	rm -f shwave test/test_shwave
	rm -rf out

.PHONY: all test run golden bench clean
