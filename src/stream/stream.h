/* stream.h - the host side of span streaming (include/pl_proto.h):
 * the message encoder (src/stream/stream_enc.c) and the streaming driver that renders
 * a frame through engine rtl and sends each line as LO writes it
 * (src/cli/stream_cmd.c, also `patchline stream`).
 *
 * Encoder: a frame is pls_enc_begin, pls_enc_line for rows in increasing y
 * (rows skipped show the background), pls_enc_end. Each call appends
 * explicitly little-endian messages to a growable pls_buf_t and keeps the
 * frame's CRC-32 (zlib's) of the frame as the board should show it: every
 * pixel in the frame's wire format, the background where a row or pixel is
 * not covered. Nothing here does I/O.
 */
#ifndef PL_STREAM_H
#define PL_STREAM_H

#include <stddef.h>
#include <stdint.h>

#include "camera.h"
#include "engine.h"
#include "pl_error.h"
#include "pl_proto.h"
#include "transport.h"

/* A growable byte buffer. Owned by the caller; pls_buf_free releases it. */
typedef struct pls_buf {
    uint8_t *data;
    size_t len, cap;
} pls_buf_t;

void pls_buf_free(pls_buf_t *b);
static inline void pls_buf_clear(pls_buf_t *b) { b->len = 0; }

/* Frame settings, as sent in FRAME_BEGIN. */
typedef struct pls_frame {
    uint32_t frame;         /* host-chosen frame number */
    uint16_t width, height; /* 1..16384 */
    uint8_t format;         /* enum plp_format */
    uint8_t compression;    /* enum plp_compression; RLD565 needs PLP_FMT_RGB565 */
    uint32_t background;    /* 0x00RRGGBB */
} pls_frame_t;

/* Encoder state, caller-owned; no allocation but the output buffer's. */
typedef struct pls_enc {
    pls_frame_t f;
    int open;           /* between begin and end */
    int32_t next_y;     /* first row not yet in the CRC */
    uint32_t crc;       /* running CRC-32 of rows 0 .. next_y - 1 */
    uint64_t spans;     /* SPAN messages this frame */
    uint8_t *row;       /* width * 3 bytes: one row in the wire format (owned) */
    uint16_t *row565;   /* width: one row as RGB565 values, for rld565 (owned) */
    uint8_t *tok;       /* rld565 token scratch (owned) */
    size_t tok_cap;
} pls_enc_t;

/* Bytes per pixel of a format on the wire (2 or 3). */
int pls_bpp(uint8_t format);
/* RGB888 -> RGB565: r >> 3 << 11 | g >> 2 << 5 | b >> 3 (truncation, as the
 * board's panel takes it). */
static inline uint16_t pls_rgb565(uint8_t r, uint8_t g, uint8_t b)
{
    return (uint16_t)((r >> 3) << 11 | (g >> 2) << 5 | (b >> 3));
}
/* CRC-32 as zlib's crc32 (IEEE 802.3, reflected, init and xorout 0xFFFFFFFF),
 * incremental: crc = pls_crc32(crc, p, n), start with 0. */
uint32_t pls_crc32(uint32_t crc, const uint8_t *p, size_t n);

/* The maximal runs of covered (nonzero) pixels of cov[0..width): writes up to
 * cap (x, length) pairs and returns how many runs there are (may exceed cap). */
typedef struct pls_span {
    uint16_t x, length;
} pls_span_t;
int pls_find_spans(const uint8_t *cov, int width, pls_span_t *out, int cap);

/* Validates f (PL_ERR_RANGE: bad size, format or compression), resets the
 * CRC and appends FRAME_BEGIN. Returns 0 or a negative pl_err. */
int pls_enc_begin(pls_enc_t *e, const pls_frame_t *f, pls_buf_t *out);
/* Row y (> every row given before, < height) finished: rgb is width RGB888
 * pixels, cov width coverage bytes (nonzero: covered). Appends LINE(y, n) and
 * n SPAN messages, one per maximal covered run (a run whose encoding exceeds
 * PLP_MAX_PAYLOAD is sent as several adjacent spans). PL_ERR_RANGE for y out
 * of order or range, PL_ERR_NOMEM. */
int pls_enc_line(pls_enc_t *e, int y, const uint8_t *rgb, const uint8_t *cov, pls_buf_t *out);
/* Completes the CRC (remaining rows are background), appends FRAME_END and
 * returns the CRC in *crc. */
int pls_enc_end(pls_enc_t *e, pls_buf_t *out, uint32_t *crc);
/* Frees the encoder's scratch (the state may be reused after begin). */
void pls_enc_free(pls_enc_t *e);

/* The CRC of a whole frame computed directly (not incrementally): what
 * pls_enc_end returns for the same rows. rgb and cov are width * height. */
uint32_t pls_frame_crc(const pls_frame_t *f, const uint8_t *rgb, const uint8_t *cov);

/* Wire decoders of the control replies: 0, or PLT_E_PROTOCOL for a short
 * reply, a wrong magic or version (GET_INFO). */
int pls_info_decode(const uint8_t *p, int n, plp_info_t *info);
int pls_status_decode(const uint8_t *p, int n, plp_status_t *st);
/* The name of an enum plp_error ("crc", "span", ...). */
const char *pls_board_error_name(unsigned e);

/* ---- the streaming driver (src/cli/stream_cmd.c) ---- */

/* What one streamed frame cost and what the board said. */
typedef struct pls_result {
    uint64_t bytes;        /* message bytes sent for the frame */
    uint64_t raw_bytes;    /* width * height * bpp */
    uint32_t crc;          /* the host's CRC of the frame */
    plp_status_t status;   /* GET_STATUS after the frame */
    double render_s;       /* render and encode time (lines are sent meanwhile) */
    double total_s;        /* including FRAME_END, the flush and GET_STATUS */
} pls_result_t;

/* Renders one frame of ss seen by cam with engine rtl (ro: the render options;
 * its observer slots must leave one free) into fb, sending each line to t as
 * LO writes it, then FRAME_END, a flush and GET_STATUS. f gives the frame
 * number, format, compression and background; its size must be fb's. The
 * board must then have shown frames_before + 1 frames with the host's CRC.
 * Returns 0, a negative pl_err (the render) or plt_err (the transport; the
 * message in d); PL_ERR_RANGE with "the board's CRC ..." when the board
 * disagrees. */
int pls_stream_frame(plt_t *t, const pls_frame_t *f, const screen_scene_t *ss, const camera_t *cam,
                     const render_opts_t *ro, framebuffer_t *fb, uint32_t frames_before, pls_result_t *res,
                     pl_diag_t *d);

/* The view v orbited by deg degrees: the eye rotated about the look-at point
 * around v->up (right-handed: positive deg is counter-clockwise seen from the
 * up side). */
view_t pls_orbit_view(const view_t *v, double deg);

#endif
