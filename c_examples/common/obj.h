/* obj.h — a small Wavefront OBJ reader: v, vn, f in all four index forms (v, v/vt, v/vt/vn,
 * v//vn), negative indices, polygons fanned into triangles; vt, o, g, s, usemtl and mtllib are
 * ignored. Every triangle corner gets its own vertex, with the file's normal or, without one, a
 * smooth normal computed from the faces around the vertex. */
#ifndef CT_EXAMPLES_OBJ_H
#define CT_EXAMPLES_OBJ_H

#include <stddef.h>

typedef struct {
    float *positions; /* 3 floats per corner */
    float *normals;   /* 3 floats per corner */
    unsigned triangles;
} mesh;

/* Reads `path` into *out (free with mesh_free); on failure writes a message naming the file
 * and line into `error` and returns 0. */
int load_obj(const char *path, mesh *out, char *error, size_t error_len);

/* Scales and moves the mesh so that it stands on the ground (y = 0), centred, 2.4 units tall
 * at most and 3 units wide at most. */
void frame_mesh(mesh *m);

/* Frees what load_obj allocated. */
void mesh_free(mesh *m);

#endif
