/* SPDX-License-Identifier: MIT */
/* test_book_rest.c -- issues 13 and 21: the book's map and documents
** stay true to the code, for Books II-III as for Book I.
**
**   test_book_rest_order the three books' banners open and close in order
**                        I, II, III; the Part banners appear in the order
**                        of the reading map at the top of shwave.c, each
**                        Part there once, its line count near the real one;
**                        Book I's code calls no function that Book II
**                        defines (but the one hook, formulation_install);
**   test_book_rest_tags  every "Eq. (..)" tag of Books II-III (from the
**                        Book II banner to the end of shwave.c) has a row in the
**                        README's map "From the paper to the code"; the
**                        tags found there are counted, so the scan is seen
**                        to reach them.
**   test_book_rest_names every `name` of the map's code column exists in
**                        shwave.c or complex_lu.c (or test/test_book.c),
**                        and one followed by "(13b)" or "(Part 13b)" is
**                        defined in that Part of shwave.c (its last
**                        definition line's banner).
**   test_book_rest_doc   every grep pattern `grep -n 'PATTERN' shwave.c` of
**                        doc/graded.md finds a line of shwave.c, and every
**                        `name()` it cites is defined there.
** Run from the directory that holds shwave.c and README.md (as make test).
** Reads files only; computes nothing; well under 0.1 s.
*/

#include <ctype.h>

#define TBR_PARTLEN 8

/* The README's section from `head` to the next "## " heading, as [*b, *e). */
static int tbr_section(const char *readme, const char *head, const char **b, const char **e)
{
  const char *m0 = strstr(readme, head), *m1;
  if (!m0) return 0;
  m1 = strstr(m0 + 1, "\n## ");
  *b = m0;
  *e = m1 ? m1 : m0 + strlen(m0);
  return 1;
}

/* The Part label ("13b", "18") of the banner "/" "* Part 13b. " that last
** precedes offset `at` in code, into part (TBR_PARTLEN); "" before Part 1. */
static void tbr_part_at(const char *code, size_t at, char *part)
{
  const char *p = code, *best = NULL;
  size_t k = 0;
  while ((p = strstr(p, "\n/* Part ")) != NULL && (size_t)(p - code) < at) { best = p + 9; p += 9; }
  part[0] = 0;
  if (!best) return;
  while (k + 1 < TBR_PARTLEN && (isdigit((unsigned char)best[k]) || islower((unsigned char)best[k]))) { part[k] = best[k]; k++; }
  part[k] = 0;
}

/* Offset of the last line of text that starts in column 0 with a
** declaration (a letter first), holds `name(` after a non-identifier
** character, and does not end with ';' (a definition, not a prototype); with
** prefix set, the first line that holds `name` followed by more of an
** identifier (the family name*).  A line "#define name" counts too.  -1 if
** none. */
static long tbr_def(const char *text, const char *name, int prefix)
{
  const char *line = text;
  size_t n = strlen(name);
  long last = -1;
  while (*line) {
    const char *eol = strchr(line, '\n'), *q;
    size_t len = eol ? (size_t)(eol - line) : strlen(line);
    if (isalpha((unsigned char)line[0]) || line[0] == '#') {
      for (q = line; q + n <= line + len; q++) {
        if (strncmp(q, name, n) != 0) continue;
        if (q > line && (isalnum((unsigned char)q[-1]) || q[-1] == '_')) continue;
        if (line[0] == '#') {
          if (strncmp(line, "#define ", 8) == 0 && q == line + 8) last = (long)(line - text);
          continue;
        }
        if (prefix ? (isalnum((unsigned char)q[n]) || q[n] == '_') : q[n] == '(') {
          const char *r = line + len;
          while (r > line && isspace((unsigned char)r[-1])) r--;
          if (r > line && r[-1] != ';') {
            last = (long)(line - text);
            if (prefix) return last;  /* a family (svg_*): where it starts */
          }
        }
      }
    }
    if (!eol) break;
    line = eol + 1;
  }
  return last;
}

/* A part label at p (after "(" ): "Part 13b" or "13b" followed by ')' or ','.
** Returns its length in part (0 if none). */
static size_t tbr_label(const char *p, char *part)
{
  size_t k = 0;
  if (strncmp(p, "Part ", 5) == 0) p += 5;
  while (k + 1 < TBR_PARTLEN && isdigit((unsigned char)p[k])) { part[k] = p[k]; k++; }
  if (k == 0) return 0;
  if (islower((unsigned char)p[k]) && k + 1 < TBR_PARTLEN) { part[k] = p[k]; k++; }
  if (p[k] != ')' && p[k] != ',') return 0;
  part[k] = 0;
  return k;
}

/* Offset of the first `mark` in code at or after `from`, or -1. */
static long tbr_find(const char *code, long from, const char *mark)
{
  const char *p = from < 0 ? NULL : strstr(code + from, mark);
  return p ? (long)(p - code) : -1;
}

/* The line number (1-based) of offset at in code. */
static long tbr_line(const char *code, long at)
{
  long n = 1, i;
  for (i = 0; i < at; i++) n += code[i] == '\n';
  return n;
}

/* The Part's number as an integer ("13b" -> 13). */
static int tbr_num(const char *part) { return atoi(part); }

/* Whether the identifier `name` followed by '(' occurs in the code (not a
** comment, not a string) of text[b, e). */
static int tbr_calls(const char *text, long b, long e, const char *name)
{
  size_t n = strlen(name);
  long i;
  for (i = b; i < e; i++) {
    if (text[i] == '/' && text[i + 1] == '*') {
      const char *q = strstr(text + i + 2, "*/");
      i = q ? (long)(q - text) + 1 : e;
      continue;
    }
    if (text[i] == '"') {
      for (i++; i < e && text[i] != '"'; i++) if (text[i] == '\\') i++;
      continue;
    }
    if (strncmp(text + i, name, n) == 0 && text[i + n] == '(' &&
        (i == 0 || !(isalnum((unsigned char)text[i - 1]) || text[i - 1] == '_')))
      return 1;
  }
  return 0;
}

static void test_book_rest_order(void)
{
  static const char *const book1[] = {"1", "2", "3", "3b", "4", "5", "6", "7", "8", "8b"};
  static const char *const marks[] = {"\n/* Book I. ", "\n/* End of Book I ", "\n/* Book II. ", "\n/* End of Book II ",
                                      "\n/* Book III. ", "\n/* End of Book III "};
  char *code = tb_slurp("shwave.c");
  char ban[40][TBR_PARTLEN], toc[40][TBR_PARTLEN], why[300] = "", one[96];
  long at[6], bline[41], tcount[40];
  int nb = 0, nt = 0, i, bad = 0, ncall = 0;
  const char *head_end, *p;
  if (!code || !(head_end = strstr(code, "\n*/"))) {  /* the end of the opening comment */
    check(0, "book: the books and Parts in the order of the reading map", "cannot read shwave.c");
    free(code);
    return;
  }
  for (i = 0; i < 6; i++) {  /* the seams, in order */
    at[i] = tbr_find(code, i ? at[i - 1] + 1 : 0, marks[i]);
    if (at[i] < 0) { bad++; snprintf(one, sizeof one, " no \"%.20s\" in order;", marks[i] + 4); strcat(why, one); break; }
  }
  for (p = code; (p = strstr(p, "\n/* Part ")) != NULL && nb < 40; p += 9) {  /* the Part banners */
    size_t k = 0;
    while (k + 1 < TBR_PARTLEN && (isdigit((unsigned char)p[9 + k]) || islower((unsigned char)p[9 + k]))) { ban[nb][k] = p[9 + k]; k++; }
    ban[nb][k] = 0;
    if (p[9 + k] != '.') continue;
    bline[nb++] = tbr_line(code, (long)(p - code) + 1);
  }
  for (p = code; p < head_end && (p = strstr(p, "\n**   Part ")) != NULL && p < head_end && nt < 40; p += 11) {  /* the map */
    size_t k = 0;
    while (k + 1 < TBR_PARTLEN && (isdigit((unsigned char)p[11 + k]) || islower((unsigned char)p[11 + k]))) { toc[nt][k] = p[11 + k]; k++; }
    toc[nt][k] = 0;
    tcount[nt++] = strtol(p + 11 + k, NULL, 10);
  }
  if (i == 6) {
    long ends[3];
    ends[0] = tbr_line(code, at[1] + 1); ends[1] = tbr_line(code, at[3] + 1); ends[2] = tbr_line(code, at[5] + 1);
    for (i = 0; i < nb; i++) {  /* each banner in its book; a Part's length runs to the next banner or its book's end */
      long l0 = bline[i], book = l0 < ends[0] ? 0 : l0 < ends[1] ? 1 : 2, next = (i + 1 < nb && bline[i + 1] < ends[book]) ? bline[i + 1] : ends[book];
      int nmb = tbr_num(ban[i]), inbook = book == 0 ? (i < 10 && strcmp(ban[i], book1[i]) == 0) : book == 1 ? (nmb >= 9 && nmb <= 16) : (nmb >= 17 && nmb <= 18);
      if (l0 < tbr_line(code, at[book * 2]) || !inbook) { bad++; snprintf(one, sizeof one, " Part %.7s out of place;", ban[i]); if (strlen(why) + strlen(one) < 280) strcat(why, one); }
      if (i > 0 && (tbr_num(ban[i]) < tbr_num(ban[i - 1]) || strcmp(ban[i], ban[i - 1]) == 0)) { bad++; snprintf(one, sizeof one, " Part %.7s after %.7s;", ban[i], ban[i - 1]); if (strlen(why) + strlen(one) < 280) strcat(why, one); }
      if (i >= nt || strcmp(toc[i], ban[i]) != 0) { bad++; snprintf(one, sizeof one, " map row %d is not Part %.7s;", i + 1, ban[i]); if (strlen(why) + strlen(one) < 280) strcat(why, one); }
      else if (labs(tcount[i] - (next - l0)) > (next - l0 > 200 ? (next - l0) / 5 : 40)) {
        bad++; snprintf(one, sizeof one, " Part %.7s: %ld lines, the map says %ld;", ban[i], next - l0, tcount[i]); if (strlen(why) + strlen(one) < 280) strcat(why, one);
      }
    }
    if (nt != nb) { bad++; snprintf(one, sizeof one, " %d map rows for %d banners;", nt, nb); strcat(why, one); }
    /* Book I calls no function that Book II defines (the one hook excepted) */
    for (p = code + at[2]; p < code + at[3]; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : code + at[3]) {
      const char *eol = strchr(p, '\n'), *par = strchr(p, '('), *nm;
      char name[64];
      size_t k;
      if (!eol || !par || par > eol || !isalpha((unsigned char)p[0]) || eol[-1] == ';' || strncmp(p, "typedef", 7) == 0) continue;
      for (nm = par; nm > p && (isalnum((unsigned char)nm[-1]) || nm[-1] == '_'); nm--) {}
      k = (size_t)(par - nm);
      if (k == 0 || k >= sizeof name) continue;
      memcpy(name, nm, k);
      name[k] = 0;
      ncall++;
      if (strcmp(name, "formulation_install") != 0 && tbr_calls(code, at[0], at[1], name)) {
        bad++; snprintf(one, sizeof one, " Book I calls %.60s;", name); if (strlen(why) + strlen(one) < 280) strcat(why, one);
      }
    }
  }
  check(bad == 0 && nb >= 19 && ncall >= 100, "book: Books I, II, III in order, the Parts in the order and near the sizes of the reading map, Book I calls nothing of Book II but its hook",
        "%d banners, %d map rows, %d Book II functions;%s", nb, nt, ncall, why[0] ? why : " -");
  free(code);
}

static void test_book_rest_tags(void)
{
  char *code = tb_slurp("shwave.c"), *readme = tb_slurp("README.md"), ct[64][TB_TAGLEN], mt[64][TB_TAGLEN];
  char miss[256] = "";
  const char *m0, *m1, *p9;
  int nc, nm, i, j, bad = 0;
  if (!code || !readme || !tbr_section(readme, "\n## From the paper to the code", &m0, &m1) ||
      !(p9 = strstr(code, "\n/* Book II. "))) {
    check(0, "book (Books II-III): Eq. tags against the README map", "cannot read shwave.c / README.md, the map or the Book II banner");
    free(code); free(readme);
    return;
  }
  nc = tb_tags(p9, strlen(p9), ct, 64);
  nm = tb_tags(m0, (size_t)(m1 - m0), mt, 64);
  for (i = 0; i < nc; i++) {
    for (j = 0; j < nm && strcmp(ct[i], mt[j]) != 0; j++) {}
    if (j == nm) { bad++; if (strlen(miss) < 200) { strcat(miss, " "); strcat(miss, ct[i]); } }
  }
  check(bad == 0 && nc >= 2, "book (Books II-III): every Eq. tag from the Book II banner to the end of shwave.c has a row in the README map",
        "%d distinct tags there (%s%s%s), %d in the map; missing:%s", nc, nc > 0 ? ct[0] : "-", nc > 1 ? ", " : "",
        nc > 1 ? ct[1] : "", nm, miss[0] ? miss : " -");
  free(code); free(readme);
}

/* The names of one group of the map's code column, pend[0..np) (pre[i]:
** a prefix such as svg_*), closed by a Part label `part` (each must then be
** defined in that Part of code) or by anything else (part NULL: each must
** be defined in code, lu or tbook).  Counts into *nparts or *nnames and
** appends what fails to wrong or missing (each 300 bytes). */
static int tbr_flush(const char *code, const char *lu, const char *tbook, char pend[][48], const int *pre, int np, const char *part,
                     int *nparts, int *nnames, char *wrong, char *missing)
{
  int q, bad = 0;
  for (q = 0; q < np; q++) {
    if (part) {
      long at = tbr_def(code, pend[q], pre[q]);
      char got[TBR_PARTLEN] = "", one[128];
      if (at >= 0) tbr_part_at(code, (size_t)at, got);
      (*nparts)++;
      if (at >= 0 && strcmp(got, part) == 0) continue;
      bad++;
      snprintf(one, sizeof one, " %.47s%s (map %.7s, code %.7s)", pend[q], pre[q] ? "*" : "", part, at < 0 ? "none" : got);
      if (strlen(wrong) + strlen(one) < 300) strcat(wrong, one);
    } else {
      (*nnames)++;
      if (tbr_def(code, pend[q], pre[q]) >= 0 || tbr_def(lu, pend[q], pre[q]) >= 0 || tbr_def(tbook, pend[q], pre[q]) >= 0) continue;
      bad++;
      if (strlen(missing) + strlen(pend[q]) + 2 < 300) { strcat(missing, " "); strcat(missing, pend[q]); }
    }
  }
  return bad;
}

static void test_book_rest_names(void)
{
  char *code = tb_slurp("shwave.c"), *lu = tb_slurp("complex_lu.c"), *tbook = tb_slurp("test/test_book.c");
  char *readme = tb_slurp("README.md");
  char missing[300] = "", wrong[300] = "";
  const char *m0, *m1, *line;
  int nnames = 0, nparts = 0, bad = 0;
  if (!code || !lu || !tbook || !readme || !tbr_section(readme, "\n## From the paper to the code", &m0, &m1)) {
    check(0, "book: the README map's names exist in the code", "cannot read shwave.c, complex_lu.c, test/test_book.c, README.md or the map");
    free(code); free(lu); free(tbook); free(readme);
    return;
  }
  for (line = m0; line && line < m1; line = strchr(line, '\n'), line = line ? line + 1 : NULL) {
    const char *eol = strchr(line, '\n'), *cell, *p;
    char pend[16][48];
    int pre[16], np = 0, bars = 0;
    if (!eol || eol > m1) eol = m1;
    if (line[0] != '|' || strncmp(line, "|---", 4) == 0) continue;
    for (cell = line, p = line; p < eol; p++)  /* the last cell: after the third '|' */
      if (*p == '|' && ++bars == 3) cell = p + 1;
    if (bars < 4) continue;
    for (p = cell; p < eol && *p != '|'; p++) {
      if (*p == '`') {
        const char *e = memchr(p + 1, '`', (size_t)(eol - p - 1));
        size_t k = 0;
        if (!e) break;
        if (e - p - 1 == 12 && strncmp(p + 1, "complex_lu.c", 12) == 0) {  /* "(`complex_lu.c`)": the group is defined there */
          int q;
          for (q = 0; q < np; q++)
            if (tbr_def(lu, pend[q], pre[q]) < 0) { bad++; if (strlen(wrong) + strlen(pend[q]) + 2 < 300) { strcat(wrong, " "); strcat(wrong, pend[q]); } }
          nparts += np;
          np = 0;
        } else {
          while (p + 1 + k < e && k + 1 < sizeof pend[0] && (isalnum((unsigned char)p[1 + k]) || p[1 + k] == '_')) k++;
          if (k > 0 && np < 16) {
            memcpy(pend[np], p + 1, k);
            pend[np][k] = 0;
            pre[np++] = p[1 + k] == '*';  /* svg_*: a prefix */
          }
        }
        p = e;
      } else if (*p == '(' || *p == ';') {  /* a group ends: at a Part label, or at any other parenthesis or ';' */
        char part[TBR_PARTLEN];
        int lab = *p == '(' && tbr_label(p + 1, part) > 0;
        if (*p == '(' && p + 1 < eol && p[1] == '`') continue;  /* "(`complex_lu.c`)" */
        bad += tbr_flush(code, lu, tbook, pend, pre, np, lab ? part : NULL, &nparts, &nnames, wrong, missing);
        np = 0;
      }
    }
    bad += tbr_flush(code, lu, tbook, pend, pre, np, NULL, &nparts, &nnames, wrong, missing);
  }
  check(bad == 0 && nparts >= 40, "book: every name of the README map is defined in the code, in the Part the map gives",
        "%d names with a Part, %d without; wrong Part:%s; missing:%s", nparts, nnames, wrong[0] ? wrong : " -",
        missing[0] ? missing : " -");
  free(code); free(lu); free(tbook); free(readme);
}

static void test_book_rest_doc(void)
{
  char *code = tb_slurp("shwave.c"), *doc = tb_slurp("doc/graded.md"), bad_pat[300] = "", bad_fn[300] = "";
  const char *p;
  int npat = 0, nfn = 0, bad = 0;
  if (!code || !doc) {
    check(0, "book: doc/graded.md's grep patterns find shwave.c's lines", "cannot read shwave.c or doc/graded.md");
    free(code); free(doc);
    return;
  }
  for (p = doc; (p = strstr(p, "grep -n '")) != NULL;) {
    const char *e = strchr(p + 9, '\'');
    char pat[128];
    size_t k;
    if (!e) break;
    k = (size_t)(e - p - 9);
    if (k == 0 || k >= sizeof pat || strncmp(e, "' shwave.c", 10) != 0) {
      bad++;
      if (strlen(bad_pat) < 240) strcat(bad_pat, " (not a fixed `grep -n '...' shwave.c`)");
    } else {
      memcpy(pat, p + 9, k);
      pat[k] = 0;
      if (!strstr(code, pat)) { bad++; if (strlen(bad_pat) + k < 240) { strcat(bad_pat, " '"); strcat(bad_pat, pat); strcat(bad_pat, "'"); } }
    }
    npat++;
    p = e + 1;
  }
  for (p = doc; (p = strstr(p, "`")) != NULL;) {  /* `name()`: a function of shwave.c */
    const char *e = strchr(p + 1, '`');
    size_t k = 0;
    if (!e) break;
    while (p + 1 + k < e && (isalnum((unsigned char)p[1 + k]) || p[1 + k] == '_')) k++;
    if (k > 0 && k < 64 && p + 1 + k + 2 == e && p[1 + k] == '(' && p[2 + k] == ')') {
      char name[64];
      memcpy(name, p + 1, k);
      name[k] = 0;
      if (tbr_def(code, name, 0) < 0) { bad++; if (strlen(bad_fn) < 240) { strcat(bad_fn, " "); strcat(bad_fn, name); } }
      nfn++;
    }
    p = e + 1;
  }
  check(bad == 0 && npat >= 10 && nfn >= 10, "book: every grep pattern of doc/graded.md finds shwave.c, every function it names is defined",
        "%d patterns, %d functions; not found:%s; not defined:%s", npat, nfn, bad_pat[0] ? bad_pat : " -", bad_fn[0] ? bad_fn : " -");
  free(code); free(doc);
}

static void run_book_rest_tests(void)
{
  test_book_rest_order();
  test_book_rest_tags();
  test_book_rest_names();
  test_book_rest_doc();
}
