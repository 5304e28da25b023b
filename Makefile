# shwave -- build, test, reproduce.  Needs only a C99 compiler and make.
#
#   make          build ./shwave
#   make run      reproduce the paper's results into out/
#   make test     build and run the test suite (ends with "N passed, M failed")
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
	@echo "wrote out/table1.csv out/table2.csv"

# Regenerates the golden files of data/ (review the diff before committing).
golden: shwave
	./test/make_golden.sh

clean:
	rm -f shwave test/test_shwave
	rm -rf out

.PHONY: all test run golden clean
