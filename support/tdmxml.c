/*
 * tdmxml.c - a CCSDS TDM in its XML form (CCSDS 505.0-B-2, NDM/XML) turned
 * into the KVN form line by line, so that one reader (tdm.c) checks both
 * forms by the same rules; each KVN line remembers the XML line it came
 * from, for the messages.  Parsed by libxml2 without network access,
 * without external entities and DTDs.
 *
 *   <tdm id="CCSDS_TDM_VERS" version="2.0">      CCSDS_TDM_VERS = 2.0
 *     <header><COMMENT>..</COMMENT>              COMMENT ..
 *       <CREATION_DATE>..</CREATION_DATE> ..     CREATION_DATE = ..
 *     <body><segment>
 *       <metadata> <KEY>v</KEY> .. </metadata>   META_START, KEY = v, META_STOP
 *       <data>                                   DATA_START
 *         <observation><EPOCH>t</EPOCH>
 *           <RANGE>v</RANGE></observation>       RANGE = t v
 *       </data>                                  DATA_STOP
 */
#include "tdmxml.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlerror.h>

typedef struct {
    char *buf;
    size_t len, cap;
    int *map;
    int n, mcap;
    char *msg;
    size_t msgn;
    int *line;
} out_t;

static int
fail(out_t *o, const xmlNode *at, const char *fmt, const char *a, const char *b)
{
    char m[300];
    snprintf(m, sizeof m, fmt, a ? a : "", b ? b : "");
    *o->line = at ? (int)xmlGetLineNo(at) : 0;
    snprintf(o->msg, o->msgn, "%s", m);
    return -1;
}

/* one KVN line, from the XML line of node */
static int
put(out_t *o, const xmlNode *node, const char *a, const char *sep, const char *b,
    const char *sep2, const char *c)
{
    size_t need = strlen(a) + strlen(sep) + strlen(b) + strlen(sep2) + strlen(c) + 2;
    if (o->len + need > o->cap) {
        size_t nc = o->cap ? 2 * o->cap : 65536;
        char *q;
        while (nc < o->len + need)
            nc *= 2;
        if (!(q = realloc(o->buf, nc)))
            return fail(o, node, "out of memory%s%s", NULL, NULL);
        o->buf = q;
        o->cap = nc;
    }
    if (o->n == o->mcap) {
        int nm = o->mcap ? 2 * o->mcap : 4096;
        int *q = realloc(o->map, (size_t)nm * sizeof *q);
        if (!q)
            return fail(o, node, "out of memory%s%s", NULL, NULL);
        o->map = q;
        o->mcap = nm;
    }
    o->len += (size_t)snprintf(o->buf + o->len, o->cap - o->len, "%s%s%s%s%s\n", a, sep, b, sep2,
                               c);
    o->map[o->n++] = (int)xmlGetLineNo(node);
    return 0;
}

static int
is(const xmlNode *n, const char *name)
{
    return n && n->type == XML_ELEMENT_NODE && !strcmp((const char *)n->name, name);
}

/* an element's text, trimmed, into buf; -1 when it has element children
 * or a line break (KVN values are one line) */
static int
text_of(out_t *o, const xmlNode *n, char *buf, size_t cap)
{
    const xmlNode *c;
    xmlChar *t;
    size_t k, b = 0;
    for (c = n->children; c; c = c->next)
        if (c->type == XML_ELEMENT_NODE)
            return fail(o, c, "<%s> inside <%s>: a keyword's value is text", (const char *)c->name,
                        (const char *)n->name);
    t = xmlNodeGetContent(n);
    if (!t)
        return fail(o, n, "out of memory%s%s", NULL, NULL);
    k = strlen((const char *)t);
    while (b < k && strchr(" \t\r\n", t[b]))
        b++;
    while (k > b && strchr(" \t\r\n", t[k - 1]))
        k--;
    if (k - b >= cap) {
        xmlFree(t);
        return fail(o, n, "<%s>: a value longer than a TDM line%s", (const char *)n->name, NULL);
    }
    memcpy(buf, t + b, k - b);
    buf[k - b] = '\0';
    xmlFree(t);
    if (strpbrk(buf, "\r\n"))
        return fail(o, n, "<%s>: a value on several lines%s", (const char *)n->name, NULL);
    return 0;
}

/* <KEY>value</KEY> children as "KEY = value" (COMMENT as "COMMENT text") */
static int
keywords(out_t *o, const xmlNode *parent)
{
    const xmlNode *c;
    char v[TDMXML_VALUE_MAX];
    for (c = parent->children; c; c = c->next) {
        if (c->type != XML_ELEMENT_NODE)
            continue;
        if (text_of(o, c, v, sizeof v) < 0)
            return -1;
        if (is(c, "COMMENT") ? put(o, c, "COMMENT", " ", v, "", "")
                             : put(o, c, (const char *)c->name, " = ", v, "", "") < 0)
            return -1;
    }
    return 0;
}

static int
observation(out_t *o, const xmlNode *obs)
{
    const xmlNode *c, *epoch = NULL, *val = NULL;
    char t[TDMXML_VALUE_MAX], v[TDMXML_VALUE_MAX];
    for (c = obs->children; c; c = c->next) {
        if (c->type != XML_ELEMENT_NODE)
            continue;
        if (is(c, "EPOCH")) {
            if (epoch)
                return fail(o, c, "two <EPOCH> in one <observation>%s%s", NULL, NULL);
            epoch = c;
        } else if (is(c, "COMMENT")) {
            continue;
        } else {
            if (val)
                return fail(o, c, "<observation> with two values (<%s> and <%s>): one each",
                            (const char *)val->name, (const char *)c->name);
            val = c;
        }
    }
    if (!epoch || !val)
        return fail(o, obs, "<observation> without %s%s", epoch ? "its value" : "<EPOCH>", NULL);
    if (text_of(o, epoch, t, sizeof t) < 0 || text_of(o, val, v, sizeof v) < 0)
        return -1;
    return put(o, val, (const char *)val->name, " = ", t, " ", v);
}

static int
segment(out_t *o, const xmlNode *seg)
{
    const xmlNode *c, *d;
    for (c = seg->children; c; c = c->next) {
        if (c->type != XML_ELEMENT_NODE)
            continue;
        if (is(c, "metadata")) {
            if (put(o, c, "META_START", "", "", "", "") < 0 || keywords(o, c) < 0 ||
                put(o, c, "META_STOP", "", "", "", "") < 0)
                return -1;
        } else if (is(c, "data")) {
            if (put(o, c, "DATA_START", "", "", "", "") < 0)
                return -1;
            for (d = c->children; d; d = d->next) {
                char v[TDMXML_VALUE_MAX];
                if (d->type != XML_ELEMENT_NODE)
                    continue;
                if (is(d, "COMMENT")) {
                    if (text_of(o, d, v, sizeof v) < 0 || put(o, d, "COMMENT", " ", v, "", "") < 0)
                        return -1;
                } else if (is(d, "observation")) {
                    if (observation(o, d) < 0)
                        return -1;
                } else {
                    return fail(o, d, "<%s> in <data>: <observation> or <COMMENT> expected",
                                (const char *)d->name, NULL);
                }
            }
            if (put(o, c, "DATA_STOP", "", "", "", "") < 0)
                return -1;
        } else {
            return fail(o, c, "<%s> in <segment>: <metadata> or <data> expected",
                        (const char *)c->name, NULL);
        }
    }
    return 0;
}

static int
convert(out_t *o, const xmlNode *root)
{
    const xmlNode *c, *s;
    xmlChar *id, *ver;
    int st = 0;
    if (!is(root, "tdm"))
        return fail(o, root, "the root element is <%s>, not <tdm>",
                    root ? (const char *)root->name : "?", NULL);
    id = xmlGetProp(root, (const xmlChar *)"id");
    ver = xmlGetProp(root, (const xmlChar *)"version");
    if (!id || strcmp((const char *)id, "CCSDS_TDM_VERS") || !ver)
        st = fail(o, root, "<tdm> needs id=\"CCSDS_TDM_VERS\" and a version%s%s", NULL, NULL);
    else
        st = put(o, root, "CCSDS_TDM_VERS", " = ", (const char *)ver, "", "");
    xmlFree(id);
    xmlFree(ver);
    for (c = root->children; st == 0 && c; c = c->next) {
        if (c->type != XML_ELEMENT_NODE)
            continue;
        if (is(c, "header")) {
            st = keywords(o, c);
        } else if (is(c, "body")) {
            for (s = c->children; st == 0 && s; s = s->next) {
                if (s->type != XML_ELEMENT_NODE)
                    continue;
                st = is(s, "segment") ? segment(o, s)
                                      : fail(o, s, "<%s> in <body>: <segment> expected",
                                             (const char *)s->name, NULL);
            }
        } else {
            st = fail(o, c, "<%s> in <tdm>: <header> or <body> expected", (const char *)c->name,
                      NULL);
        }
    }
    return st;
}

int
tdmxml_is_xml(const char *buf, size_t len)
{
    size_t i = 0;
    if (len >= 3 && !memcmp(buf, "\xef\xbb\xbf", 3))
        i = 3;
    while (i < len && strchr(" \t\r\n", buf[i]))
        i++;
    return i < len && buf[i] == '<';
}

int
tdmxml_to_kvn(const char *buf, size_t len, const char *name, tdmxml_kvn *k, char *msg,
              size_t msgn, int *line)
{
    xmlDoc *doc;
    out_t o;
    int st;
    memset(k, 0, sizeof(*k));
    memset(&o, 0, sizeof o);
    o.msg = msg;
    o.msgn = msgn;
    o.line = line;
    *line = 0;
    if (len > (size_t)0x7fffffff)
        return snprintf(msg, msgn, "larger than 2 GiB"), -1;
    /* no network, no entity substitution, no DTD loading; errors come back
     * through xmlGetLastError, not on stderr */
    doc = xmlReadMemory(buf, (int)len, name, NULL,
                        XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    if (!doc) {
        const xmlError *e = xmlGetLastError();
        char m[256];
        size_t l;
        snprintf(m, sizeof m, "%s", e && e->message ? e->message : "not well-formed XML");
        l = strlen(m);
        while (l && (m[l - 1] == '\n' || m[l - 1] == ' '))
            m[--l] = '\0';
        *line = e ? e->line : 0;
        snprintf(msg, msgn, "XML: %s", m);
        return -1;
    }
    st = convert(&o, xmlDocGetRootElement(doc));
    xmlFreeDoc(doc);
    if (st < 0) {
        free(o.buf);
        free(o.map);
        return -1;
    }
    k->text = o.buf ? o.buf : calloc(1, 1);
    k->len = o.len;
    k->line = o.map;
    k->n = o.n;
    return 0;
}

void
tdmxml_free(tdmxml_kvn *k)
{
    free(k->text);
    free(k->line);
    memset(k, 0, sizeof(*k));
}

/* text with &, <, > escaped */
static void
esc(FILE *f, const char *s, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (s[i] == '&')
            fputs("&amp;", f);
        else if (s[i] == '<')
            fputs("&lt;", f);
        else if (s[i] == '>')
            fputs("&gt;", f);
        else
            fputc(s[i], f);
    }
}

/* "KEY = VALUE" -> key, value (pointers into line); 0 or -1 */
static int
kv(const char *line, size_t n, size_t *klen, const char **val, size_t *vlen)
{
    const char *eq = memchr(line, '=', n), *v;
    size_t k;
    if (!eq)
        return -1;
    for (k = (size_t)(eq - line); k > 0 && line[k - 1] == ' '; k--)
        ;
    for (v = eq + 1; v < line + n && *v == ' '; v++)
        ;
    *klen = k;
    *val = v;
    *vlen = (size_t)(line + n - v);
    return 0;
}

int
tdmxml_from_kvn(const char *kvn, size_t len, FILE *f)
{
    const char *p = kvn, *end = kvn + len;
    int state = 0;   /* 0 header, 1 metadata, 2 data, 3 between segments */
    fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n", f);
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p)), *v;
        size_t n = nl ? (size_t)(nl - p) : (size_t)(end - p), k, vl;
        const char *line = p;
        p = nl ? nl + 1 : end;
        if (n && line[n - 1] == '\r')
            n--;
        if (n == 0)
            continue;
        if (!strncmp(line, "CCSDS_TDM_VERS", 14)) {
            if (kv(line, n, &k, &v, &vl) < 0)
                return -1;
            fputs("<tdm xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
                  "xsi:noNamespaceSchemaLocation=\"https://sanaregistry.org/r/ndmxml_unqualified/"
                  "ndmxml-2.0.0-master-2.0.xsd\" id=\"CCSDS_TDM_VERS\" version=\"", f);
            esc(f, v, vl);
            fputs("\">\n  <header>\n", f);
            continue;
        }
        if (n == 10 && !strncmp(line, "META_START", 10)) {
            fputs(state == 0 ? "  </header>\n  <body>\n" : "", f);
            fputs("    <segment>\n      <metadata>\n", f);
            state = 1;
            continue;
        }
        if (n == 9 && !strncmp(line, "META_STOP", 9)) {
            fputs("      </metadata>\n", f);
            continue;
        }
        if (n == 10 && !strncmp(line, "DATA_START", 10)) {
            fputs("      <data>\n", f);
            state = 2;
            continue;
        }
        if (n == 9 && !strncmp(line, "DATA_STOP", 9)) {
            fputs("      </data>\n    </segment>\n", f);
            state = 3;
            continue;
        }
        if (!strncmp(line, "COMMENT", 7) && (n == 7 || line[7] == ' ')) {
            const char *c = line + 7;
            while (c < line + n && *c == ' ')
                c++;
            fputs(state == 0 ? "    " : state == 1 ? "        " : "        ", f);
            fputs("<COMMENT>", f);
            esc(f, c, (size_t)(line + n - c));
            fputs("</COMMENT>\n", f);
            continue;
        }
        if (kv(line, n, &k, &v, &vl) < 0)
            return -1;
        if (state == 2) {
            /* KEY = EPOCH VALUE */
            const char *sp = memchr(v, ' ', vl);
            if (!sp)
                return -1;
            fputs("        <observation><EPOCH>", f);
            esc(f, v, (size_t)(sp - v));
            fputs("</EPOCH><", f);
            esc(f, line, k);
            fputc('>', f);
            while (sp < v + vl && *sp == ' ')
                sp++;
            esc(f, sp, (size_t)(v + vl - sp));
            fputs("</", f);
            esc(f, line, k);
            fputs("></observation>\n", f);
        } else {
            fputs(state == 0 ? "    <" : "        <", f);
            esc(f, line, k);
            fputc('>', f);
            esc(f, v, vl);
            fputs("</", f);
            esc(f, line, k);
            fputs(">\n", f);
        }
    }
    fputs(state == 0 ? "  </header>\n</tdm>\n" : "  </body>\n</tdm>\n", f);
    return ferror(f) ? -1 : 0;
}
