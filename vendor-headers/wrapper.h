/* fivebar's own wrapper header: bindgen reads this, and through it the system MuJoCo headers.
 * Nothing here is copied from MuJoCo; the declarations below are the project's C shim (shim.c). */
#ifndef FIVEBAR_WRAPPER_H
#define FIVEBAR_WRAPPER_H

#include <mujoco/mujoco.h>

#if !defined(mjVERSION_HEADER) || mjVERSION_HEADER != 222
#error "fivebar needs the MuJoCo 2.2.2 headers (mjVERSION_HEADER 222): apt-get install libmujoco-dev"
#endif

/* Size of the message buffers the shim fills (bytes, NUL included). */
#define FB_MSG_LEN 1024

/* Install the error and warning handlers. Idempotent; call once before any other MuJoCo call. */
void fb_install_handlers(void);

/* Last error / warning message captured on the calling thread ("" if none); fb_clear_messages
 * empties both. */
const char* fb_last_error(void);
const char* fb_last_warning(void);
void fb_clear_messages(void);

/* An empty in-memory file system for the loaders (heap-allocated; NULL if out of memory), and
 * its release. The loaders put the model file in, load it, and take it out again. */
mjVFS* fb_vfs_new(void);
void fb_vfs_free(mjVFS* vfs);

/* Guarded calls: each runs the MuJoCo function under setjmp, so that mju_error returns here
 * instead of exiting the process. Return 0 on success, 1 if MuJoCo raised an error
 * (message in fb_last_error). */
int fb_load_xml_string(mjVFS* vfs, const char* xml, int xml_len, mjModel** out, char* error,
                       int error_sz);
int fb_load_mjb_buffer(mjVFS* vfs, const void* buf, int buf_len, mjModel** out);
int fb_make_data(const mjModel* m, mjData** out);
int fb_step(const mjModel* m, mjData* d);
int fb_step1(const mjModel* m, mjData* d);
int fb_step2(const mjModel* m, mjData* d);
int fb_forward(const mjModel* m, mjData* d);
int fb_save_model_file(const mjModel* m, const char* filename);
int fb_jac_site(const mjModel* m, const mjData* d, mjtNum* jacp, mjtNum* jacr, int site);
int fb_contact_force(const mjModel* m, const mjData* d, int id, mjtNum* result);
int fb_subtree_vel(const mjModel* m, mjData* d);
int fb_mul_m(const mjModel* m, const mjData* d, mjtNum* res, const mjtNum* vec);

#endif
