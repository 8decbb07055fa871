/*
 * confusion_svg.c - the confusion matrix picture (confusion_svg.h).
 */
#include "confusion_svg.h"

#include <string.h>

static void put_escaped(FILE *out, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '<': fputs("&lt;", out); break;
        case '>': fputs("&gt;", out); break;
        case '&': fputs("&amp;", out); break;
        case '"': fputs("&quot;", out); break;
        default:
            if ((unsigned char)*s < 0x20) fputc('?', out);
            else fputc(*s, out);
        }
    }
}

int confusion_svg_write(FILE *out, const char *title, const char *const *names, int n,
                        const long *counts)
{
    const int cell = 64, left = 90, top = 70, bottom = 40;
    int w = left + n * cell + 20, h = top + n * cell + bottom;
    fprintf(out, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
                 "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\">\n", w, h, w, h);
    fprintf(out, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", w, h);
    fputs("<text x=\"10\" y=\"20\" font-size=\"14\">", out);
    put_escaped(out, title ? title : "");
    fputs("</text>\n", out);
    fprintf(out, "<text x=\"%d\" y=\"44\" font-size=\"11\" text-anchor=\"middle\">predicted</text>\n",
            left + n * cell / 2);
    fprintf(out, "<text x=\"14\" y=\"%d\" font-size=\"11\" transform=\"rotate(-90 14 %d)\" "
                 "text-anchor=\"middle\">true class</text>\n", top + n * cell / 2, top + n * cell / 2);
    for (int k = 0; k < n; k++) {
        fprintf(out, "<text x=\"%d\" y=\"%d\" font-size=\"11\" text-anchor=\"middle\">", left + k * cell + cell / 2,
                top - 8);
        put_escaped(out, names[k]);
        fprintf(out, "</text>\n<text x=\"%d\" y=\"%d\" font-size=\"11\" text-anchor=\"end\">", left - 6,
                top + k * cell + cell / 2 + 4);
        put_escaped(out, names[k]);
        fputs("</text>\n", out);
    }
    for (int t = 0; t < n; t++) {
        long row = 0;
        for (int p = 0; p < n; p++) row += counts[t * n + p];
        for (int p = 0; p < n; p++) {
            long c = counts[t * n + p];
            double f = row > 0 ? (double)c / (double)row : 0.0;
            /* white to dark blue */
            int r = (int)(255 - 225 * f + 0.5), g = (int)(255 - 175 * f + 0.5), b = (int)(255 - 75 * f + 0.5);
            int x = left + p * cell, y = top + t * cell;
            fprintf(out, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"#%02x%02x%02x\" "
                         "stroke=\"#999\"/>\n", x, y, cell, cell, r, g, b);
            const char *ink = f > 0.55 ? "white" : "black";
            fprintf(out, "<text x=\"%d\" y=\"%d\" font-size=\"13\" text-anchor=\"middle\" fill=\"%s\">%ld</text>\n",
                    x + cell / 2, y + cell / 2, ink, c);
            if (row > 0)
                fprintf(out, "<text x=\"%d\" y=\"%d\" font-size=\"10\" text-anchor=\"middle\" fill=\"%s\">%d%%</text>\n",
                        x + cell / 2, y + cell / 2 + 14, ink, (int)(100.0 * f + 0.5));
        }
    }
    fputs("</svg>\n", out);
    return ferror(out) ? -1 : 0;
}
