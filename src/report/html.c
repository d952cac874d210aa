/* HTML helpers of the report page: number formats (as eval --json writes
 * a number; significant digits for reading), the date, the style sheet,
 * table cells and headers, the state badge and a YAML block.  A file of its
 * own: every section of the page (page.c, sections.c, validate.c) writes
 * through these, so a cell looks the same everywhere. */
#define _XOPEN_SOURCE 700 /* open_memstream */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "report/internal.h"
#include "sidewind/io.h"

/* As `sidewind eval --json` writes a number (%.10g; null if not finite). */
void rh_fmt_json(char *b, size_t cap, double v)
{
    if (isfinite(v)) snprintf(b, cap, "%.10g", v);
    else snprintf(b, cap, "null");
}

/* For reading: `sig` significant digits, fixed notation between 1e-4 and
 * 1e7 (trailing zeros kept: the digits shown are the digits known). */
void rh_fmt_sig(char *b, size_t cap, double v, int sig)
{
    if (!isfinite(v)) {
        snprintf(b, cap, "%s", isnan(v) ? "\xe2\x80\x94" : v > 0 ? "\xe2\x88\x9e" : "-\xe2\x88\x9e");
        return;
    }
    if (v == 0) {
        snprintf(b, cap, "0");
        return;
    }
    double a = fabs(v);
    if (a < 1e-4 || a >= 1e7) {
        snprintf(b, cap, "%.*e", sig - 1, v);
        return;
    }
    int e = (int)floor(log10(a));
    int dec = sig - 1 - e;
    if (dec < 0) dec = 0;
    snprintf(b, cap, "%.*f", dec, v);
    /* rounding may have added a digit (9.9996 -> 10.000): one decimal fewer */
    double back = strtod(b, NULL);
    if (dec > 0 && fabs(back) >= pow(10, e + 1)) snprintf(b, cap, "%.*f", dec - 1, v);
    if (!strcmp(b, "-0") || !strncmp(b, "-0.", 3)) {
        /* -0.000 is shown as 0.000 */
        int allzero = 1;
        for (const char *p = b + 1; *p; p++)
            if (*p != '0' && *p != '.') allzero = 0;
        if (allzero) memmove(b, b + 1, strlen(b));
    }
}

void rh_date_str(char *b, size_t cap, long long t)
{
    time_t tt = (time_t)t;
    struct tm tm;
    if (gmtime_r(&tt, &tm)) strftime(b, cap, "%Y-%m-%d %H:%M UTC", &tm);
    else snprintf(b, cap, "%lld", t);
}

static const char *const css[] = {
    ":root{--fg:#1b2230;--muted:#5d6675;--line:#d9dde4;--head:#e9eef4;--navy:#1f3b57;--diff:#fff0b3;"
    "--diffbar:#d39e00;--best:#dcf2e2}\n",
    "*{box-sizing:border-box}\n",
    "html{-webkit-print-color-adjust:exact;print-color-adjust:exact}\n",
    "body{margin:0;font:15px/1.45 'DejaVu Sans',system-ui,-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;"
    "color:var(--fg);background:#fff}\n",
    "header.top{background:var(--navy);color:#fff;padding:20px 0 16px}\n",
    ".wrap{max-width:1280px;margin:0 auto;padding:0 24px}\n",
    "h1{font-size:25px;margin:0 0 6px;font-weight:700;letter-spacing:.2px}\n",
    "header .sub{margin:0;color:#d5e1ed;font-size:14px}\n",
    "nav.toc{background:#f3f5f8;border-bottom:1px solid var(--line);font-size:14px}\n",
    "nav.toc .wrap{padding-top:8px;padding-bottom:8px}\n",
    "nav.toc a{color:var(--navy);text-decoration:none;margin-right:18px;white-space:nowrap}\n",
    "nav.toc a:hover{text-decoration:underline}\n",
    "main{padding-bottom:40px}\n",
    "h2{font-size:21px;color:var(--navy);border-bottom:2px solid var(--navy);padding-bottom:4px;margin:34px 0 12px}\n",
    "h3{font-size:17px;margin:22px 0 8px}\n",
    "p{margin:6px 0 10px;max-width:1000px}\n",
    ".note{color:var(--muted);font-size:13.5px}\n",
    "table{border-collapse:collapse;font-variant-numeric:tabular-nums;margin:6px 0 14px;font-size:14px}\n",
    "th,td{border-bottom:1px solid var(--line);padding:3px 10px;text-align:left;vertical-align:baseline}\n",
    "thead th{position:sticky;top:0;background:var(--head);z-index:2;border-bottom:2px solid #9aa6b6;"
    "vertical-align:bottom}\n",
    "td.num,th.num{text-align:right}td.num{white-space:nowrap}\n",
    "tbody tr:nth-child(even) td{background:#fafbfc}\n",
    "tr.sect th{background:#f1f4f8;color:var(--navy);font-weight:700;padding-top:7px;border-bottom:1px solid #c5ccd6}\n",
    "td.diff{background:var(--diff)!important;font-weight:700;box-shadow:inset 3px 0 0 var(--diffbar)}\n",
    "td.best{background:var(--best)!important;font-weight:700}\n",
    "td.na{color:#8a919c}\n",
    "table.experiments tr.disagree td{background:#fdf0f0}\n",
    ".key{font-family:'DejaVu Sans Mono',ui-monospace,Menlo,Consolas,monospace;font-size:12.5px}\n",
    "td.help{color:var(--muted);font-size:12.5px;max-width:420px;min-width:180px}\n",
    ".tscroll{overflow-x:auto;max-width:100%}\n",
    ".nw{white-space:nowrap}\n",
    ".unit{color:var(--muted);font-size:12.5px;white-space:nowrap}\n",
    ".sw{display:inline-block;width:22px;height:4px;vertical-align:middle;margin-right:6px;border-radius:2px}\n",
    ".file{display:block;font-weight:400;color:var(--muted);font-size:11.5px;font-family:'DejaVu Sans Mono',"
    "ui-monospace,monospace;overflow-wrap:normal;word-break:normal;max-width:300px;margin-left:auto}\n",
    ".badge{display:inline-block;padding:0 7px;border-radius:9px;font-size:12px;font-weight:700;line-height:18px}\n",
    ".b-ok{background:#d4efdc;color:#17492a}.b-stuck{background:#fde1c6;color:#873600}"
    ".b-fail{background:#f9d2d2;color:#8b0000}\n",
    ".small{font-size:12px;color:var(--muted)}\n",
    "ul.find{margin:6px 0 12px 0;padding-left:22px;max-width:1050px}ul.find li{margin:3px 0}\n",
    ".figs{display:grid;grid-template-columns:repeat(auto-fit,minmax(540px,1fr));gap:16px;margin:10px 0 8px}\n",
    "figure{margin:0;border:1px solid var(--line);border-radius:6px;padding:8px 10px 8px;background:#fff;"
    "break-inside:avoid}\n",
    "figcaption{font-size:13px;color:var(--muted);margin-top:4px}\n",
    "svg.plot{width:100%;height:auto;display:block}\n",
    ".legend{display:flex;flex-wrap:wrap;gap:1px 14px;margin:2px 0 2px 5%;font-size:12.5px;line-height:17px}"
    ".legend .lg{display:inline-flex;align-items:center;gap:4px}svg.lgs{flex:none}\n",
    ".renders{display:grid;grid-template-columns:repeat(auto-fill,minmax(430px,1fr));gap:12px;margin:8px 0 16px;"
    "align-items:start}\n",
    ".renders figure{padding:6px}\n",
    ".renders .pair{display:flex;gap:6px}.renders .pair img{width:50%;height:auto;border:1px solid #eceef2;"
    "border-radius:3px;background:#fff}\n",
    "details{margin:6px 0}summary{cursor:pointer;color:var(--navy)}\n",
    "pre{background:#f6f7f9;border:1px solid var(--line);border-radius:4px;padding:8px 10px;font-size:12px;"
    "overflow-x:auto;max-height:420px}\n",
    "code{font-family:'DejaVu Sans Mono',ui-monospace,monospace;font-size:12.5px;background:#f1f3f6;padding:0 3px;"
    "border-radius:3px}\n",
    "input.onlydiff{margin:0 6px 0 0;vertical-align:middle}label.onlydiff{font-size:13.5px;color:var(--navy);"
    "cursor:pointer}\n",
    "#onlydiff:checked~table.cands tr.same,#onlydiff:checked~.tscroll table.cands tr.same{display:none}\n",
    "footer{border-top:1px solid var(--line);color:var(--muted);font-size:12.5px;padding:10px 0 30px}\n",
    "@media print{header.top{background:none;color:#000;border-bottom:2px solid #000;padding:0 0 6px}"
    "header .sub{color:#333}nav.toc,input.onlydiff,label.onlydiff{display:none}.wrap{max-width:none;padding:0}"
    "thead th{position:static}body{font-size:11pt}table{font-size:9.5pt}"
    ".figs{grid-template-columns:1fr 1fr;gap:8px}figure,tr{break-inside:avoid}h2,h3{break-after:avoid}"
    "pre{max-height:none;white-space:pre-wrap}details{display:none}td.help{font-size:8pt}.file{font-size:7.5pt;"
    "max-width:170px}.renders{grid-template-columns:1fr 1fr 1fr}.renders figure{break-inside:avoid}"
    "figcaption{font-size:8.5pt}}\n"};

void rh_css(rb_buf *b)
{
    for (size_t i = 0; i < sizeof css / sizeof css[0]; i++) rb_puts(b, css[i]);
}

/* A file path, escaped, that may break only after a '/': each part up to
 * and with its '/' is a span that does not wrap (the browser would break
 * after a '-' too), with a <wbr> between them. */
void rh_path(rb_buf *b, const char *path)
{
    for (const char *p = path; p && *p;) {
        const char *e = strchr(p, '/');
        size_t n = e ? (size_t)(e - p) + 1 : strlen(p);
        rb_puts(b, "<span class=\"nw\">");
        char part[512];
        while (n) {
            size_t m = n < sizeof part - 1 ? n : sizeof part - 1;
            memcpy(part, p, m);
            part[m] = '\0';
            rb_html(b, part);
            p += m, n -= m;
        }
        rb_puts(b, "</span>");
        if (e && p[0]) rb_puts(b, "<wbr>");
    }
}

void rh_td_text(rb_buf *b, const char *cls, const char *text)
{
    rb_puts(b, "<td");
    if (cls && *cls) rb_printf(b, " class=\"%s\"", cls);
    rb_puts(b, ">");
    rb_html(b, text);
    rb_puts(b, "</td>");
}

void rh_cand_head(rb_buf *b, const sw_report *r, const char *first, int files)
{
    rb_puts(b, "<thead><tr>");
    rb_puts(b, first);
    for (int i = 0; i < r->nd; i++) {
        char hex[8];
        rp_colour_hex(rep_cand_colour(i), hex);
        rb_printf(b, "<th class=\"num\" data-design=\"%d\"><span class=\"sw\" style=\"background:%s\"></span>", i, hex);
        rb_html(b, r->c[i].label);
        if (files) {
            rb_puts(b, "<span class=\"file\">");
            rh_path(b, r->c[i].path[0] ? r->c[i].path : "(embedded default)");
            rb_puts(b, "</span>");
        }
        rb_puts(b, "</th>");
    }
    rb_puts(b, "</tr></thead>\n");
}

void rh_state_badge(rb_buf *b, const tres *q, double mg)
{
    if (q->st == SW_ERR_NO_STEADY || (!q->st && !q->r.converged)) {
        rb_puts(b, "<span class=\"badge b-fail\">no steady state</span>");
    } else if (q->st) {
        rb_puts(b, "<span class=\"badge b-fail\">failed</span>");
    } else if (q->r.stuck) {
        char m[40];
        rh_fmt_sig(m, sizeof m, q->r.stick_margin / mg, 3);
        rb_printf(b, "<span class=\"badge b-stuck\">stuck</span> <span class=\"small\">margin %s m g</span>", m);
    } else {
        rb_puts(b, "<span class=\"badge b-ok\">moving</span>");
    }
}

void rh_num_cell(rb_buf *b, double v, int sig)
{
    char s[48];
    rh_fmt_sig(s, sizeof s, v, sig);
    rh_td_text(b, isfinite(v) ? "num" : "num na", s);
}

void rh_yaml_block(rb_buf *b, int is_design, const void *obj)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = sw__open_memstream(&buf, &len);
    if (!f) return;
    if (is_design) sw_design_write_yaml(f, (const sw_design *)obj);
    else sw_terrain_write_yaml(f, (const sw_terrain *)obj);
    fclose(f);
    rb_puts(b, "<pre>");
    if (buf) rb_html(b, buf);
    rb_puts(b, "</pre>");
    free(buf);
}
