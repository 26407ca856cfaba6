/* cli.c — the demo's command line. */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "demo.h"
#include "options.h"

static void usage(FILE *to) {
    fprintf(to,
            "usage: embree_demo [options]\n"
            "  --width N        picture width in pixels (default 1280)\n"
            "  --height N       picture height in pixels (default 720)\n"
            "  --spp N          samples per pixel, stratified (default 16)\n"
            "  --threads N      render threads (default: all cores)\n"
            "  --bounces N      mirror bounces after the first hit (default 2)\n"
            "  --exposure EV    exposure in stops, applied when writing (default 0)\n"
            "  --out FILE       output picture, .png, .exr or .hdr (default demo.png)\n"
            "  --scene S        'spheres' (default), 'textured' (brushed metals on a ground\n"
            "                   of puddles), 'furnace' (GGX spheres without and with energy\n"
            "                   compensation under a white sky) or PATH.obj\n"
            "  --mode M         'direct' (default: the lecture's direct lighting plus mirror\n"
            "                   bounces) or 'path' (path tracing: BRDF sampling, next-event\n"
            "                   estimation with MIS, Russian roulette)\n"
            "  --describe       print where each sphere and shadow lands in the picture, exit\n"
            "  --help           this text\n");
}


int parse_options(int argc, char **argv, options *o) {
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    o->width = 1280; o->height = 720; o->spp = 16; o->bounces = 2; o->exposure = 0.0f;
    o->threads = cores > 0 ? (int)cores : 1;
    o->out = "demo.png"; o->scene = "spheres"; o->describe = 0; o->path = 0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *value = i + 1 < argc ? argv[i + 1] : NULL;
        int ok = 1, takes_value = 1;
        if (!strcmp(a, "--help")) { usage(stdout); exit(EXIT_SUCCESS); }
        else if (!strcmp(a, "--describe")) { o->describe = 1; takes_value = 0; }
        else if (!value) ok = 0;
        else if (!strcmp(a, "--width")) ok = parse_int(value, 1, 16384, &o->width);
        else if (!strcmp(a, "--height")) ok = parse_int(value, 1, 16384, &o->height);
        else if (!strcmp(a, "--spp")) ok = parse_int(value, 1, 65536, &o->spp);
        else if (!strcmp(a, "--threads")) ok = parse_int(value, 1, 1024, &o->threads);
        else if (!strcmp(a, "--bounces")) ok = parse_int(value, 0, 16, &o->bounces);
        else if (!strcmp(a, "--out")) o->out = value;
        else if (!strcmp(a, "--scene")) o->scene = value;
        else if (!strcmp(a, "--mode")) {
            ok = !strcmp(value, "direct") || !strcmp(value, "path");
            o->path = !strcmp(value, "path");
        }
        else if (!strcmp(a, "--exposure")) ok = parse_float(value, &o->exposure);
        else ok = 0;
        if (!ok) {
            fprintf(stderr, DEMO ": bad option %s%s%s\n", a, value && takes_value ? " " : "",
                    value && takes_value ? value : "");
            usage(stderr);
            return 0;
        }
        i += takes_value;
    }
    return 1;
}

/* ------------------------------------------------------------------------------------------ */
/* A small OBJ reader: v, vn, f in all four index forms (v, v/vt, v/vt/vn, v//vn), negative
 * indices, polygons fanned into triangles; vt, o, g, s, usemtl and mtllib are ignored. Every
 * triangle corner gets its own vertex, with the file's normal or, without one, a smooth
 * normal computed from the faces around the vertex.                                         */
