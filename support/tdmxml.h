/*
 * tdmxml.h - private to support/: a CCSDS TDM in XML (CCSDS 505.0-B-2)
 * turned into KVN lines for tdm.c's reader (tdm_read detects the form
 * by the first character, '<'), with the XML line of each KVN line.
 * Prefix tdmxml_.
 */
#ifndef SELFCAL_SUPPORT_TDMXML_H
#define SELFCAL_SUPPORT_TDMXML_H

#include <stddef.h>

#define TDMXML_VALUE_MAX 256

typedef struct {
    char *text;                   /* the KVN text (malloc'd) */
    size_t len;
    int *line;                    /* [n] the XML line of KVN line k + 1 */
    int n;
} tdmxml_kvn;

/* does the text begin (after a byte-order mark and blanks) with '<' */
int tdmxml_is_xml(const char *buf, size_t len);

/* tdmxml_to_kvn - 0, or -1 with the reason in msg and its XML line in
 * *line (0: none) */
int tdmxml_to_kvn(const char *buf, size_t len, const char *name, tdmxml_kvn *k, char *msg,
                  size_t msgn, int *line);
void tdmxml_free(tdmxml_kvn *k);

/* tdmxml_from_kvn - a KVN TDM (tdm_write's) written as XML to f; 0 or -1 */
#include <stdio.h>
int tdmxml_from_kvn(const char *kvn, size_t len, FILE *f);

#endif
