/* The anchors' hole labels (src/parts/label.c, issue 15): the strokes of
 * the default design's labels are convex, at least two nozzle widths wide
 * (the least width of a convex polygon, over its edges, from its vertices),
 * 4 mm high or more, apart from each other (a rib of two nozzle widths
 * between ticks, a gap between the segments of a character), inside the
 * plate and clear of the motor recess, screws and bore; the labelled
 * anchors are closed, 2-manifold and free of self-intersections (CGAL), and
 * the volume the labels remove is the strokes' area times the depth (they
 * are disjoint prisms of straight edges: no tessellation, so the two
 * meshes differ by float rounding only); the margin anchor.label_room on
 * both sides of its limit, against the row's width and the ticks' rib: past
 * it the labels are left out and the design is not refused. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "parts/internal.h"
#include "sidewind/sidewind.h"

static double area(const label_stroke *s)
{
    double a = 0;
    for (int j = 0; j < s->n; j++) {
        int k = (j + 1) % s->n;
        a += s->x[j] * s->y[k] - s->x[k] * s->y[j];
    }
    return 0.5 * a;
}

/* The least width of a convex polygon: over its edges, the farthest vertex
 * from the edge's line. */
static double width(const label_stroke *s)
{
    double w = INFINITY;
    for (int j = 0; j < s->n; j++) {
        int k = (j + 1) % s->n;
        double ex = s->x[k] - s->x[j], ey = s->y[k] - s->y[j], L = hypot(ex, ey), far = 0;
        if (L < 1e-12) continue;
        for (int i = 0; i < s->n; i++) far = fmax(far, fabs(ex * (s->y[i] - s->y[j]) - ey * (s->x[i] - s->x[j])) / L);
        w = fmin(w, far);
    }
    return w;
}

static int convex_ccw(const label_stroke *s)
{
    for (int j = 0; j < s->n; j++) {
        int k = (j + 1) % s->n, l = (j + 2) % s->n;
        double c = (s->x[k] - s->x[j]) * (s->y[l] - s->y[k]) - (s->y[k] - s->y[j]) * (s->x[l] - s->x[k]);
        if (!(c > 0)) return 0;
    }
    return 1;
}

static double pt_seg(double px, double py, double ax, double ay, double bx, double by)
{
    double ex = bx - ax, ey = by - ay, t = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey);
    t = fmin(1, fmax(0, t));
    return hypot(px - ax - t * ex, py - ay - t * ey);
}

/* The distance between two disjoint convex polygons (0 if they overlap:
 * a vertex of one inside the other). */
static double dist(const label_stroke *a, const label_stroke *b)
{
    double d = INFINITY;
    for (int w = 0; w < 2; w++) {
        const label_stroke *p = w ? b : a, *q = w ? a : b;
        for (int i = 0; i < p->n; i++) {
            int inside = 1;
            for (int j = 0; j < q->n; j++) {
                int k = (j + 1) % q->n;
                d = fmin(d, pt_seg(p->x[i], p->y[i], q->x[j], q->y[j], q->x[k], q->y[k]));
                if ((q->x[k] - q->x[j]) * (p->y[i] - q->y[j]) - (q->y[k] - q->y[j]) * (p->x[i] - q->x[j]) <= 0)
                    inside = 0;
            }
            if (inside) return 0;
        }
    }
    return d;
}

static label_stroke strokes[LABEL_MAX_STROKES];

/* A tick: a rectangle whose first edge runs along it, 3 strokes long (the
 * bar of '1' and the point have edges of 1 and 5.5 strokes). */
static int is_tick(const label_stroke *t, double s)
{
    return t->n == 4 && fabs(hypot(t->x[1] - t->x[0], t->y[1] - t->y[0]) - 3 * s) < 1e-9;
}

static void test_default_strokes(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    pgeo p;
    assert_int_equal(geo_derive(&p, &d, 0), SW_OK);
    double noz = d.nozzle * 1e3, s = 2 * noz;
    assert_true(label_depth(&p) >= 3 * d.layer_height * 1e3 - 1e-12 && label_depth(&p) >= 0.6 - 1e-12);
    for (int tail = 0; tail < 2; tail++) {
        int n = label_strokes(&p, tail, strokes, LABEL_MAX_STROKES);
        /* 0, 7.5, 15, 22.5, 30 and a degree sign: 6 + 3 + 1 + 1 + 5 (+ 1 + 5) + 5 + 1 + 5 + 4 strokes, 5 ticks */
        assert_int_equal(n, 6 + 4 + (3 + 1 + 5) + (1 + 5) + (5 + 5 + 1 + 5) + (5 + 6) + 5);
        double rf = tail ? p.bore_r : fmax(p.motor_r, p.screw_circle_r + p.screw_r);
        double ylo = INFINITY, yhi = -INFINITY;
        for (int i = 0; i < n; i++) {
            assert_true(convex_ccw(&strokes[i]));
            if (!(width(&strokes[i]) >= s - 1e-9)) fail_msg("stroke %d is %.4f mm wide", i, width(&strokes[i]));
            for (int j = 0; j < strokes[i].n; j++) {
                double x = strokes[i].x[j], y = strokes[i].y[j], r = hypot(x, y);
                /* clear of the recess or bore by two nozzle widths, inside the foot by as much */
                if (!(r >= rf + s - 1e-9)) fail_msg("stroke %d reaches %.3f mm from the axis", i, r);
                assert_true(fabs(x) <= 0.5 * p.foot_w - s + 1e-9 && y >= -p.foot_b + s - 1e-9);
                if (!is_tick(&strokes[i], s)) ylo = fmin(ylo, y), yhi = fmax(yhi, y);
            }
            for (int k = 0; k < i; k++) {
                double g = dist(&strokes[i], &strokes[k]);
                if (!(g >= 0.2)) fail_msg("strokes %d and %d are %.4f mm apart", k, i, g);
            }
        }
        assert_true(yhi - ylo >= 4.0); /* the characters' height */
        /* the ticks (one after each label): a rib of two nozzle widths between neighbours */
        for (int q = 1; q < 5; q++) {
            int a = 0, b = 0, seen = 0;
            for (int i = 0; i < n; i++) {
                if (!is_tick(&strokes[i], s)) continue;
                if (seen == q - 1) a = i;
                if (seen == q) b = i;
                seen++;
            }
            assert_int_equal(seen, 5);
            assert_true(dist(&strokes[a], &strokes[b]) >= s - 1e-9);
        }
    }
}

/* The labelled anchors against the same anchors built without labels. */
static void test_labelled_anchors(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    pgeo p;
    assert_int_equal(geo_derive(&p, &d, 0), SW_OK);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    for (int tail = 0; tail < 2; tail++) {
        sw_part_kind kind = tail ? SW_PART_TAIL_ANCHOR : SW_PART_HEAD_ANCHOR;
        sw_part_mesh with, without;
        sw_mesh_checks c;
        p.labels = 1;
        assert_int_equal(build_checked(&p, kind, &o, 1, &with, &c), SW_OK);
        assert_true(c.ok && c.closed && c.manifold && !c.self_intersecting);
        p.labels = 0;
        assert_int_equal(build_checked(&p, kind, &o, 0, &without, NULL), SW_OK);
        int n = label_strokes(&p, tail, strokes, LABEL_MAX_STROKES);
        double a = 0;
        for (int i = 0; i < n; i++) a += area(&strokes[i]);
        assert_true(fabs(label_area(&p, tail) - a) <= 1e-9 * a); /* the volume model's figure (no strokes stored) */
        double removed = sw_part_mesh_volume(&without) - sw_part_mesh_volume(&with), want = a * label_depth(&p);
        /* both meshes are rounded to float: 2^-24 of ~30 mm (1.8e-6 mm) over
         * their ~9000 mm^2 surface is 0.016 mm^3 each */
        if (!(fabs(removed - want) <= 0.05))
            fail_msg("%s: the labels remove %.4f mm^3, their strokes %.4f mm^2 x %.2f mm = %.4f", tail ? "tail" : "head",
                     removed, a, label_depth(&p), want);
        print_message("%s anchor: %d strokes, %.3f mm^2 x %.2f mm = %.3f mm^3, removed %.3f mm^3\n",
                      tail ? "tail" : "head", n, a, label_depth(&p), want, removed);
        sw_part_mesh_free(&with);
        sw_part_mesh_free(&without);
    }
}

/* The labels' room for design d: anchor.label_room where they fit; where
 * they do not, minus p->label_short, the anchors built without them, the
 * margin +INFINITY (it does not apply) and the design not refused. */
static double room_of(const sw_design *d, int *labelled)
{
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n;
    assert_int_equal(sw_parts_margins(d, m, SW_PARTS_MAX_MARGINS, &n, NULL), SW_OK);
    pgeo p;
    assert_int_equal(geo_derive(&p, d, 0), SW_OK);
    *labelled = p.labels;
    for (size_t i = 0; i < n; i++)
        if (!strcmp(m[i].name, "anchor.label_room")) {
            assert_true(p.labels ? m[i].value >= 0 && p.label_short == 0 : m[i].value == INFINITY);
            return p.labels ? m[i].value : -p.label_short;
        }
    fail_msg("no margin anchor.label_room");
    return NAN;
}

/* The row along the foot: a foot narrower than the default leaves
 * (foot_w - 2 s) - the row's width, the row by the font's metrics in
 * strokes s (docs/parts.md): a digit 3.25 wide, '1' and '.' 1, 1 between
 * characters, 3 between labels; "0°" "7.5" "15" "22.5" "30" are
 * 7.5 + 9.5 + 5.25 + 13.75 + 7.5 + 4 x 3 = 55.5 s.  The strokes (ink) stay
 * within that width. */
static void test_margin_by_foot_width(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    pgeo p;
    assert_int_equal(geo_derive(&p, &d, 0), SW_OK);
    double s = 2 * d.nozzle * 1e3, T = 55.5 * s;
    int n = label_strokes(&p, 0, strokes, LABEL_MAX_STROKES);
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < strokes[i].n; j++)
            if (!is_tick(&strokes[i], s)) lo = fmin(lo, strokes[i].x[j]), hi = fmax(hi, strokes[i].x[j]);
    assert_true(hi - lo <= T + 1e-9 && hi - lo >= T - s); /* the '3' of "30" starts with its top, s / 2 + 0.25 s in */
    int labelled;
    double base = room_of(&d, &labelled);
    assert_true(labelled && base >= 0);
    /* narrower feet: the row's room is the margin once it is the least term */
    for (double fw = 40.3; fw <= 50.01; fw += 1.0) /* the limit, 46.0, between two */ {
        assert_int_equal(sw_design_set(&d, "anchor.foot_width_mm", fw), SW_OK);
        double want = fmin(base, (fw - 2 * s) - T), got = room_of(&d, &labelled);
        if (!(fabs(got - want) <= 1e-9)) fail_msg("foot %.1f mm: room %.6f, expected %.6f", fw, got, want);
        assert_int_equal(labelled, want >= 0);
    }
}

/* Holes closer together: the ticks' rib, their inner ends' distance less
 * a stroke, is the margin (measured on the tick strokes, which label.c
 * lays out also where they do not fit). */
static void test_margin_by_hole_spacing(void **state)
{
    (void)state;
    int seen_fail = 0, seen_hold = 0;
    for (double step = 4.0; step <= 8.0; step += 0.5) {
        sw_design d;
        sw_design_default(&d);
        for (int i = 0; i < 5; i++) d.slope_holes[i] = step * i * SW_DEG;
        d.slope = 2 * step * SW_DEG;
        /* below 6 deg the holes take 3 rows: a journal long enough for the tail's deeper hood */
        assert_int_equal(sw_design_set(&d, "rod.journal_length_mm", 20), SW_OK);
        pgeo p;
        geo_derive(&p, &d, 1);
        double s = 2 * d.nozzle * 1e3, rib = INFINITY;
        for (int tail = 0; tail < 2; tail++) {
            int n = label_strokes(&p, tail, strokes, LABEL_MAX_STROKES), prev = -1;
            for (int i = 0; i < n; i++) {
                if (!is_tick(&strokes[i], s)) continue;
                if (prev >= 0) rib = fmin(rib, dist(&strokes[prev], &strokes[i]) - s);
                prev = i;
            }
        }
        int labelled;
        double got = room_of(&d, &labelled);
        /* the margin takes the rib at the nearer tick's inner end on the
         * rays' distance less a stroke: never more than the rib measured
         * between the polygons, so a margin that holds keeps a rib of s */
        if (!(got <= rib + 1e-9)) fail_msg("step %.1f deg: margin %.6f, rib %.6f", step, got, rib);
        /* and not far below it: the polygons' distance adds h (1 - cos dtheta)
         * (0.004 mm at 8 deg) and the inner corner's slide past the
         * neighbour's end (measured 0.022 mm at most) */
        if (!(got >= rib - 0.05)) fail_msg("step %.1f deg: margin %.6f, rib %.6f", step, got, rib);
        print_message("holes %.1f deg apart: margin %.4f mm, rib - s %.4f mm\n", step, got, rib);
        assert_int_equal(labelled, got >= 0);
        seen_fail |= got < 0, seen_hold |= got >= 0;
    }
    assert_true(seen_fail && seen_hold);
}

/* A 0.6 mm nozzle: strokes of 1.2 mm make the row 66.6 mm long, wider
 * than the default's 50 mm feet; the design still exports, without labels. */
static void test_coarse_nozzle_leaves_labels_out(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "printer.nozzle_mm", 0.6), SW_OK);
    /* a bed the rod fits whole: a split rod's pin holes want a finer nozzle (rod.joint_pin_wall) */
    assert_int_equal(sw_design_set(&d, "printer.bed_x_mm", 400), SW_OK);
    assert_int_equal(sw_design_set(&d, "printer.bed_y_mm", 400), SW_OK);
    int labelled;
    double room = room_of(&d, &labelled);
    assert_false(labelled);
    /* the row's term: (foot - 2 s) - 55.5 s at s = 1.2 mm */
    double s = 1.2, want = (d.foot_width * 1e3 - 2 * s) - 55.5 * s;
    if (!(fabs(room - want) <= 1e-9)) fail_msg("room %.6f, expected %.6f", room, want);
    sw_part_geometry g;
    assert_int_equal(sw_parts_geometry(&g, &d), SW_OK);
}

/* A 0.3 mm nozzle: strokes stay 0.8 mm (more than its two widths) and
 * the characters 4.4 mm high. */
static void test_fine_nozzle_keeps_the_size(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "printer.nozzle_mm", 0.3), SW_OK);
    pgeo p;
    assert_int_equal(geo_derive(&p, &d, 0), SW_OK);
    assert_true(p.labels);
    int n = label_strokes(&p, 0, strokes, LABEL_MAX_STROKES);
    double ylo = INFINITY, yhi = -INFINITY, wmin = INFINITY;
    for (int i = 0; i < n; i++) {
        wmin = fmin(wmin, width(&strokes[i]));
        if (!is_tick(&strokes[i], 0.8))
            for (int j = 0; j < strokes[i].n; j++) ylo = fmin(ylo, strokes[i].y[j]), yhi = fmax(yhi, strokes[i].y[j]);
    }
    assert_true(wmin >= 0.8 - 1e-9 && yhi - ylo >= 4.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_strokes),
        cmocka_unit_test(test_labelled_anchors),
        cmocka_unit_test(test_margin_by_foot_width),
        cmocka_unit_test(test_margin_by_hole_spacing),
        cmocka_unit_test(test_coarse_nozzle_leaves_labels_out),
        cmocka_unit_test(test_fine_nozzle_keeps_the_size),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
