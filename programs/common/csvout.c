/*
 * csvout.c - CSV output (see csvout.h).
 */
#include "csvout.h"

#include <math.h>
#include <string.h>

static int status(FILE *out) { return ferror(out) ? -1 : 0; }

int csv_string(FILE *out, const char *s)
{
    if (s == NULL) s = "";
    size_t len = strlen(s);
    int quote = strpbrk(s, ",\"\r\n") != NULL || (len > 0 && (s[0] == ' ' || s[len - 1] == ' '));
    if (!quote) {
        fputs(s, out);
        return status(out);
    }
    fputc('"', out);
    for (; *s; s++) {
        if (*s == '"') fputc('"', out);
        fputc(*s, out);
    }
    fputc('"', out);
    return status(out);
}

/* snprintf writes the locale's decimal point; every byte that cannot be part of a C-locale
 * number is taken for (a byte of) it and the run written as one '.'. */
int csv_double(FILE *out, double v)
{
    char raw[48];
    if (isnan(v)) fputs("nan", out);
    else if (isinf(v)) fputs(v > 0 ? "inf" : "-inf", out);
    else {
        snprintf(raw, sizeof raw, "%.9g", v == 0.0 ? 0.0 : v); /* no "-0" */
        int dot = 0;
        for (const char *c = raw; *c; c++) {
            if ((*c >= '0' && *c <= '9') || *c == '-' || *c == '+' || *c == 'e') {
                fputc(*c, out);
                dot = 0;
            } else if (!dot) {
                fputc('.', out);
                dot = 1;
            }
        }
    }
    return status(out);
}

int csv_header(FILE *out, const char *const *names, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (i > 0) fputc(',', out);
        csv_string(out, names[i]);
    }
    fputc('\n', out);
    return status(out);
}

int csv_row(FILE *out, const char *label, const double *v, size_t n)
{
    if (label != NULL) {
        csv_string(out, label);
        if (n > 0) fputc(',', out);
    }
    for (size_t i = 0; i < n; i++) {
        if (i > 0) fputc(',', out);
        csv_double(out, v[i]);
    }
    fputc('\n', out);
    return status(out);
}
