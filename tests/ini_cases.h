/*
 * ini_cases.h - INI inputs both configuration parsers must refuse with the
 * same message (support/inipolicy.c: selfcald's daemon/scd_conf.c and
 * selfcal-replay's support/prepconf.c): tests/test_scd_conf.c and
 * tests/test_prepconf.c append each text to a valid 4-line base of their
 * own, so line 5 is the first line of a case.  Issue 14, defect 8: before
 * one policy, prepconf took every one of them (the long line split by
 * inih's 200-byte buffer, its rest "min_el_deg = 60" setting the cut-off).
 */
#ifndef SELFCAL_TESTS_INI_CASES_H
#define SELFCAL_TESTS_INI_CASES_H

#define X10 "xxxxxxxxxx"
#define X100 X10 X10 X10 X10 X10 X10 X10 X10 X10 X10
#define LONG_MSG "line longer than 197 characters: refused (not split: the rest would " \
                 "be read as a line of its own)"

typedef struct {
    const char *legend;
    const char *text;      /* after the base's 4 lines */
    const char *msg;       /* the whole message after "t.conf:" */
} ini_case;

static const ini_case ini_cases[] = {
    /* 199 characters of comment, then a key: inih's fgets-sized buffer
     * cut it after 199 and parsed the rest as a line */
    {"long comment with a trailing key",
     "[cutoff]\n;" X100 X10 X10 X10 X10 X10 X10 X10 X10 X10 "xxxxxxxx" "min_el_deg = 60\n",
     "6: " LONG_MSG},
    {"one character over the limit (198)", "[cutoff]\n#" X100 X10 X10 X10 X10 X10 X10 X10 X10
     X10 "xxxxxxx\n", "6: " LONG_MSG},
    {"a 600-character line: its line, not its pieces", "[cutoff]\nenable = yes\n#" X100 X100
     X100 X100 X100 X100 "\nmin_el_deg = 5\n", "7: " LONG_MSG},
    /* at the limit (197) it is taken, and the lines after it count right */
    {"line at the limit, then an error on its own line", "[cutoff]\n#" X100 X10 X10 X10 X10
     X10 X10 X10 X10 X10 "xxxxxx\nenable = yes\nmin_el_deg = 100\n",
     "8: [cutoff] min_el_deg: 100 is outside [-90, 90]"},
    {"key given twice", "[cutoff]\nmin_el_deg = 5\nenable = yes\nmin_el_deg = 60\n",
     "8: [cutoff] min_el_deg: given twice (first at line 6)"},
    {"section given twice", "[cutoff]\nmin_el_deg = 5\n[refraction]\npressure_hpa = 1000\n"
     "[cutoff]\nenable = yes\n",
     "9: [cutoff]: section given twice (first at line 5): give each section once"},
    {"continuation line", "[cutoff]\nmin_el_deg = 5\n   60\n",
     "7: continuation line (an indented line after a key): not supported: give the value "
     "on the key's line"},
    {"indented section after a key (a continuation to inih)",
     "[cutoff]\nmin_el_deg = 5\n\t[refraction]\npressure_hpa = 1000\n",
     "7: continuation line (an indented line after a key): not supported: give the value "
     "on the key's line"},
    {"unknown section, even empty", "[cutof]\n[cutoff]\nenable = yes\n",
     "5: unknown section [cutof]"},
    /* strtod alone reads "0x28" as 40 and takes "nan" (selfcal/parse.h) */
    {"hexadecimal value", "[cutoff]\nmin_el_deg = 0x28\n",
     "6: [cutoff] min_el_deg: '0x28' is not a number (decimal notation)"},
    {"nan value", "[cutoff]\nmin_el_deg = nan\n",
     "6: [cutoff] min_el_deg: 'nan' is not a number (decimal notation)"},
    {"syntax error after a comment and a blank line", "[cutoff]\n# c\n\nmin_el_deg 5\n",
     "8: syntax error: expected '[section]' or 'key = value'"},
};

#define N_INI_CASES ((int)(sizeof(ini_cases) / sizeof(ini_cases[0])))

#endif
