/* fivebar C shim around MuJoCo 2.2.2.
 *
 * MuJoCo reports fatal errors through mju_error, whose default handler prints, waits for a key
 * on stdin and calls exit(1); warnings go to MUJOCO_LOG.TXT in the working directory. A batch
 * run must never do either. We install our own handlers: messages are copied into thread-local
 * buffers and an error long-jumps back to the guarded call that is running on this thread, which
 * returns 1. Rust turns that into an Err. No Rust code is ever called from C.
 */
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "wrapper.h"

static _Thread_local char fb_error_msg[FB_MSG_LEN];
static _Thread_local char fb_warning_msg[FB_MSG_LEN];
static _Thread_local jmp_buf* fb_jump;

static void fb_copy(char* dst, const char* src) {
  strncpy(dst, src ? src : "", FB_MSG_LEN - 1);
  dst[FB_MSG_LEN - 1] = '\0';
}

static void fb_on_error(const char* msg) {
  fb_copy(fb_error_msg, msg);
  if (fb_jump) {
    longjmp(*fb_jump, 1);
  }
  /* An error outside a guarded call: there is no safe way to continue. */
  abort();
}

static void fb_on_warning(const char* msg) {
  fb_copy(fb_warning_msg, msg);
}

void fb_install_handlers(void) {
  mju_user_error = fb_on_error;
  mju_user_warning = fb_on_warning;
}

const char* fb_last_error(void) { return fb_error_msg; }
const char* fb_last_warning(void) { return fb_warning_msg; }
void fb_clear_messages(void) {
  fb_error_msg[0] = '\0';
  fb_warning_msg[0] = '\0';
}

/* Run STMT under setjmp; 1 if mju_error fired during it. */
#define FB_GUARD(STMT)                 \
  do {                                 \
    jmp_buf env;                       \
    jmp_buf* saved = fb_jump;          \
    if (setjmp(env)) {                 \
      fb_jump = saved;                 \
      return 1;                        \
    }                                  \
    fb_jump = &env;                    \
    STMT;                              \
    fb_jump = saved;                   \
  } while (0)

/* A heap-allocated, empty VFS (mjVFS is about 2 MB: it lives on the heap, and mj_defaultVFS
 * zeroes all of it, so a caller that loads many models makes one and reuses it); NULL (message
 * in fb_error_msg) if out of memory. */
mjVFS* fb_vfs_new(void) {
  mjVFS* vfs = (mjVFS*)malloc(sizeof(mjVFS));
  if (!vfs) {
    fb_copy(fb_error_msg, "out of memory allocating mjVFS");
    return NULL;
  }
  mj_defaultVFS(vfs);
  return vfs;
}

void fb_vfs_free(mjVFS* vfs) {
  if (vfs) {
    mj_deleteVFS(vfs);
    free(vfs);
  }
}

#define FB_XML_NAME "fivebar_model.xml"
#define FB_MJB_NAME "fivebar_model.mjb"

/* Load the model file `name` (MJCF, or MJB when `mjb`) holding the `len` bytes at `data`
 * through `vfs`, under setjmp. The file is put into `vfs` for the load and taken out again, so
 * `vfs` is empty before and after. 0 and *out set on success, 1 on failure (message in
 * fb_error_msg, and for MJCF in `error`). */
static int fb_load_guarded(mjVFS* vfs, const char* name, const void* data, int len, int mjb,
                           mjModel** out, char* error, int error_sz) {
  mjModel* m = NULL;
  *out = NULL;
  if (mj_makeEmptyFileVFS(vfs, name, len) != 0) {
    fb_copy(fb_error_msg, "could not create the in-memory model file");
    return 1;
  }
  memcpy(vfs->filedata[mj_findFileVFS(vfs, name)], data, (size_t)len);
  {
    jmp_buf env;
    jmp_buf* saved = fb_jump;
    if (setjmp(env)) {
      fb_jump = saved;
      mj_deleteFileVFS(vfs, name);
      return 1;
    }
    fb_jump = &env;
    m = mjb ? mj_loadModel(name, vfs) : mj_loadXML(name, vfs, error, error_sz);
    fb_jump = saved;
  }
  mj_deleteFileVFS(vfs, name);
  if (!m) {
    if (mjb && !fb_error_msg[0]) fb_copy(fb_error_msg, "mj_loadModel could not read the MJB buffer");
    return 1;
  }
  *out = m;
  return 0;
}

int fb_load_xml_string(mjVFS* vfs, const char* xml, int xml_len, mjModel** out, char* error,
                       int error_sz) {
  return fb_load_guarded(vfs, FB_XML_NAME, xml, xml_len, 0, out, error, error_sz);
}

int fb_load_mjb_buffer(mjVFS* vfs, const void* buf, int buf_len, mjModel** out) {
  return fb_load_guarded(vfs, FB_MJB_NAME, buf, buf_len, 1, out, NULL, 0);
}

int fb_make_data(const mjModel* m, mjData** out) {
  *out = NULL;
  FB_GUARD(*out = mj_makeData(m));
  if (!*out) {
    fb_copy(fb_error_msg, "mj_makeData returned NULL");
    return 1;
  }
  return 0;
}

int fb_step(const mjModel* m, mjData* d) { FB_GUARD(mj_step(m, d)); return 0; }
int fb_step1(const mjModel* m, mjData* d) { FB_GUARD(mj_step1(m, d)); return 0; }
int fb_step2(const mjModel* m, mjData* d) { FB_GUARD(mj_step2(m, d)); return 0; }
int fb_forward(const mjModel* m, mjData* d) { FB_GUARD(mj_forward(m, d)); return 0; }

/* Saved to a file, not a buffer: in 2.2.2 mj_sizeModel reports the in-memory size, which is
 * larger than the serialised model, so a buffer-sized .mjb carries trailing bytes that
 * mj_loadModel rejects ("Model file is too large"). */
int fb_save_model_file(const mjModel* m, const char* filename) {
  FB_GUARD(mj_saveModel(m, filename, NULL, 0));
  return 0;
}

int fb_jac_site(const mjModel* m, const mjData* d, mjtNum* jacp, mjtNum* jacr, int site) {
  FB_GUARD(mj_jacSite(m, d, jacp, jacr, site));
  return 0;
}

int fb_contact_force(const mjModel* m, const mjData* d, int id, mjtNum* result) {
  FB_GUARD(mj_contactForce(m, d, id, result));
  return 0;
}

int fb_subtree_vel(const mjModel* m, mjData* d) {
  FB_GUARD(mj_subtreeVel(m, d));
  return 0;
}

int fb_mul_m(const mjModel* m, const mjData* d, mjtNum* res, const mjtNum* vec) {
  FB_GUARD(mj_mulM(m, d, res, vec));
  return 0;
}
