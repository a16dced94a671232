/* plb.c - the display board's portable core (interface in plb.h, wire format
 * in pl_proto.h and docs/protocol.md).
 *
 * One byte-driven state machine: the result depends only on the bytes, never
 * on how they were split (a chunk is cut at message and buffer boundaries and
 * each piece handled as the single bytes would be). Everything refused from
 * the host is counted in st.errors (VERIFY); PLB_ASSERT guards only our own
 * invariants.
 *
 * State kept in existing plb_t fields:
 *  - between messages (hdr_n < PLP_HDR_BYTES): cur.magic is PLP_MAGIC while in
 *    sync, 0 while resynchronising after a bad magic (bytes are dropped until
 *    a 'P','L' pair), so one loss of sync counts one PLP_E_MAGIC;
 *  - inside a message (hdr_n == PLP_HDR_BYTES): cur.type is the type being
 *    read, or PLB__SKIP once the message was refused: the rest of its payload
 *    is dropped, counted byte by byte in st.errors[0].
 *
 * Display contract: every frame_begin is followed by exactly one frame_end:
 * ok = 1 when FRAME_END's CRC matched, ok = 0 when it did not or the frame was
 * dropped (an error, a new FRAME_BEGIN, RESET). A span refused half-way may
 * already have been partly drawn; its frame then ends with ok = 0.
 *
 * Pure C99 freestanding: stdint, stddef and string.h's memcpy/memset only.
 */
#include <string.h>

#include "plb.h"
#include "plb_crc_table.h"
#include "rld565.h"

#if __STDC_HOSTED__ && !defined(PLB_NO_ASSERT)
#include <assert.h>
#define PLB_ASSERT(c) assert(c)
#elif !defined(PLB_NO_ASSERT)
#define PLB_ASSERT(c) ((c) ? (void)0 : __builtin_trap())
#else
#define PLB_ASSERT(c) ((void)0)
#endif

#define PLB__SKIP 0u     /* cur.type of a refused message */
#define PLB__MAGIC0 0x50u /* 'P', the first byte of PLP_MAGIC on the wire */
#define PLB__MAGIC1 0x4Cu /* 'L' */

/* ---- CRC-32 (IEEE, reflected, as zlib's crc32): four bytes a step by
 * table slicing (plb_crc_table.h, 4 KiB), then a byte a step. The board's
 * CPU spends most of a sparse frame here (every pixel is in the CRC,
 * background included): docs/firmware.md measures it. ---- */

uint32_t plb_crc32(uint32_t crc, const uint8_t *p, size_t n)
{
    const uint32_t *t0 = plb__crc_t[0], *t1 = plb__crc_t[1], *t2 = plb__crc_t[2], *t3 = plb__crc_t[3];
    const uint8_t *end4 = p + (n & ~(size_t)3), *end = p + n;
    crc = ~crc;
    for (; p != end4; p += 4) {
        uint32_t c = crc ^ ((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
        crc = t3[c & 0xFFu] ^ t2[(c >> 8) & 0xFFu] ^ t1[(c >> 16) & 0xFFu] ^ t0[c >> 24];
    }
    for (; p != end; p++)
        crc = (crc >> 8) ^ t0[(crc ^ *p) & 0xFFu];
    return ~crc;
}

/* ---- frame helpers ---- */

static unsigned plb__bpp(const plb_t *b)
{
    return b->fb.format == PLP_FMT_RGB888 ? 3u : 2u;
}

/* Bytes of pix[] used per display call: whole pixels only. */
static uint32_t plb__pix_cap(const plb_t *b)
{
    return (uint32_t)(sizeof b->pix / plb__bpp(b) * plb__bpp(b));
}

/* The background in the frame's wire format. 0x00RRGGBB to RGB565 keeps
 * each channel's top bits (truncation, no rounding). Returns bytes a pixel. */
static unsigned plb__bg(const plb_t *b, uint8_t out[3])
{
    uint32_t c = b->fb.background;
    unsigned r = (c >> 16) & 0xFFu, g = (c >> 8) & 0xFFu, bl = c & 0xFFu;
    if (b->fb.format == PLP_FMT_RGB888) {
        out[0] = (uint8_t)r;
        out[1] = (uint8_t)g;
        out[2] = (uint8_t)bl;
        return 3;
    }
    plp_put16(out, (r >> 3) << 11 | (g >> 2) << 5 | (bl >> 3));
    return 2;
}

/* npx background pixels into the running CRC. */
static void plb__crc_bg(plb_t *b, uint32_t npx)
{
    uint8_t one[3], pat[48]; /* 48: a whole number of 2- and 3-byte pixels */
    unsigned k = plb__bg(b, one), i, c;
    uint32_t per = (uint32_t)(sizeof pat / k);
    for (i = 0; i < sizeof pat; i += k) /* no division: the board's CPU has none */
        for (c = 0; c < k; c++)
            pat[i + c] = one[c];
    while (npx) {
        uint32_t m = npx < per ? npx : per;
        b->crc = plb_crc32(b->crc, pat, (size_t)m * k);
        npx -= m;
    }
}

/* Background for every pixel from (next_row, next_col) up to, not including,
 * (row, col), in row-major order. */
static void plb__crc_gap(plb_t *b, int32_t row, int32_t col)
{
    while (b->next_row < row) {
        plb__crc_bg(b, (uint32_t)(b->fb.width - b->next_col));
        b->next_row++;
        b->next_col = 0;
    }
    if (col > b->next_col) {
        plb__crc_bg(b, (uint32_t)(col - b->next_col));
        b->next_col = col;
    }
}

static void plb__frame_drop(plb_t *b)
{
    if (!b->in_frame)
        return;
    b->in_frame = 0;
    if (b->disp && b->disp->frame_end)
        b->disp->frame_end(b->ctx, 0, b->crc);
}

/* Count error `code` and drop the open frame. */
static void plb__fail(plb_t *b, unsigned code)
{
    PLB_ASSERT(code > PLP_OK && code < PLP_E_COUNT);
    b->st.errors[code]++;
    b->st.last_error = (uint16_t)code;
    plb__frame_drop(b);
}

/* ---- messages ---- */

static void plb__line_done(plb_t *b)
{
    plb__crc_gap(b, b->line_y + 1, 0);
    if (b->disp && b->disp->line_end)
        b->disp->line_end(b->ctx, (uint16_t)b->line_y);
}

/* Hands the gathered pixels to the CRC and the display. */
static void plb__pix_flush(plb_t *b)
{
    uint32_t n;
    if (!b->pix_n)
        return;
    PLB_ASSERT(b->pix_n % plb__bpp(b) == 0 && b->pix_n <= sizeof b->pix);
    n = b->pix_n / plb__bpp(b);
    PLB_ASSERT(n <= b->span_done);
    b->crc = plb_crc32(b->crc, b->pix, b->pix_n);
    if (b->disp && b->disp->pixels)
        b->disp->pixels(b->ctx, (uint16_t)(b->span_x + b->span_done - n), (uint16_t)b->line_y, b->pix,
                        (uint16_t)n);
    b->pix_n = 0;
}

static void plb__span_done(plb_t *b)
{
    plb__pix_flush(b);
    b->next_x = (int32_t)b->span_x + b->span_len;
    b->next_col = b->next_x;
    b->spans_left--;
    if (!b->spans_left)
        plb__line_done(b);
}

static void plb__on_frame_begin(plb_t *b)
{
    const uint8_t *f = b->fixed;
    plp_frame_begin_t fb;
    fb.frame = plp_get32(f);
    fb.width = plp_get16(f + 4);
    fb.height = plp_get16(f + 6);
    fb.format = f[8];
    fb.compression = f[9];
    fb.reserved = plp_get16(f + 10);
    fb.background = plp_get32(f + 12) & 0xFFFFFFu;
    if (fb.width == 0 || fb.height == 0 || fb.width > b->cfg.width || fb.height > b->cfg.height ||
        fb.format > PLP_FMT_RGB888 || !(b->cfg.formats & (1u << fb.format)) ||
        (fb.compression != PLP_COMP_NONE &&
         !(fb.compression == PLP_COMP_RLD565 && fb.format == PLP_FMT_RGB565 &&
           (b->cfg.features & PLP_FEAT_RLD565)))) {
        plb__fail(b, PLP_E_FORMAT);
        return;
    }
    b->fb = fb;
    b->in_frame = 1;
    b->line_y = -1;
    b->spans_left = 0;
    b->next_x = 0;
    b->next_row = 0;
    b->next_col = 0;
    b->crc = 0;
    if (b->disp && b->disp->frame_begin)
        b->disp->frame_begin(b->ctx, fb.width, fb.height, fb.format, fb.background);
}

static void plb__on_line(plb_t *b)
{
    uint16_t y = plp_get16(b->fixed), count = plp_get16(b->fixed + 2);
    /* spans still due, y not after the last line or off the frame, or more
     * spans than non-empty, non-overlapping ones could fit */
    if (b->spans_left || (int32_t)y <= b->line_y || y >= b->fb.height || count > b->fb.width) {
        plb__fail(b, PLP_E_LINE);
        return;
    }
    plb__crc_gap(b, y, 0);
    b->line_y = y;
    b->spans_left = count;
    b->next_x = 0;
    if (!count)
        plb__line_done(b);
}

static void plb__on_frame_end(plb_t *b)
{
    uint32_t host = plp_get32(b->fixed);
    if (b->spans_left) {
        plb__fail(b, PLP_E_LINE);
        return;
    }
    plb__crc_gap(b, b->fb.height, 0);
    b->st.last_crc = b->crc;
    if (b->crc != host) {
        plb__fail(b, PLP_E_CRC);
        return;
    }
    b->in_frame = 0;
    b->st.frames_shown++;
    if (b->disp && b->disp->frame_end)
        b->disp->frame_end(b->ctx, 1, b->crc);
}

/* The 4 fixed bytes of a SPAN are in: check them and set up its pixels. */
static int plb__on_span(plb_t *b)
{
    uint16_t x = plp_get16(b->fixed), len = plp_get16(b->fixed + 2);
    if (b->fb.compression == PLP_COMP_NONE && b->cur.length != PLP_SPAN_BYTES + (uint32_t)len * plb__bpp(b)) {
        plb__fail(b, PLP_E_LENGTH);
        return -1;
    }
    if (len == 0 || (int32_t)x < b->next_x || (uint32_t)x + len > b->fb.width) {
        plb__fail(b, PLP_E_SPAN);
        return -1;
    }
    plb__crc_gap(b, b->line_y, x);
    b->span_x = x;
    b->span_len = len;
    b->span_done = 0;
    b->pix_n = 0;
    b->prev565 = 0; /* RLD565: every span starts from 0x0000 */
    b->tok = 0;
    b->tok_left = 0;
    b->lit_n = 0;
    return 0;
}

static void plb__emit565(plb_t *b, uint16_t v)
{
    plp_put16(b->pix + b->pix_n, v);
    b->pix_n += 2;
    b->span_done++;
    if (b->pix_n == sizeof b->pix)
        plb__pix_flush(b);
}

/* One byte of an RLD565 token stream. Returns 0, or -1 when refused. */
static int plb__rld_byte(plb_t *b, uint8_t c)
{
    uint16_t v;
    if (!b->tok_left) {
        unsigned k = rld565_token_pixels(c);
        if (k > (unsigned)(b->span_len - b->span_done)) {
            plb__fail(b, PLP_E_SPAN); /* past the span: overrun or trailing bytes */
            return -1;
        }
        b->tok = c;
        if (rld565_token_kind(c) == RLD565_RUN) {
            while (k--)
                plb__emit565(b, (uint16_t)b->prev565);
            return 0;
        }
        b->tok_left = (uint8_t)k;
        b->lit_n = 0;
        return 0;
    }
    if (rld565_token_kind(b->tok) == RLD565_LITERAL) {
        b->lit[b->lit_n++] = c;
        if (b->lit_n < 2)
            return 0;
        b->lit_n = 0;
        v = plp_get16(b->lit);
    } else if (rld565_delta_apply((uint16_t)b->prev565, c, &v) != RLD565_OK) {
        plb__fail(b, PLP_E_SPAN);
        return -1;
    }
    b->prev565 = v;
    b->tok_left--;
    plb__emit565(b, v);
    return 0;
}

/* The header is in: check it against the type and the frame state. */
static void plb__hdr_byte(plb_t *b, uint8_t c);

static void plb__msg_begin(plb_t *b)
{
    plp_hdr_t *h = &b->cur;
    unsigned code = PLP_OK;
    int lost = h->magic != PLP_MAGIC;
    h->magic = PLP_MAGIC;
    h->type = b->hdr[2];
    h->flags = b->hdr[3]; /* reserved: ignored */
    h->length = plp_get32(b->hdr + 4);
    b->got = 0;
    b->fixed_n = 0;
    switch (h->type) {
    case PLP_FRAME_BEGIN:
        if (h->length != PLP_FRAME_BEGIN_BYTES)
            code = PLP_E_LENGTH;
        break;
    case PLP_LINE:
        if (h->length != PLP_LINE_BYTES)
            code = PLP_E_LENGTH;
        break;
    case PLP_FRAME_END:
        if (h->length != PLP_FRAME_END_BYTES)
            code = PLP_E_LENGTH;
        break;
    case PLP_SPAN: {
        /* raw: exact length checked once x and length are in */
        uint32_t min = PLP_SPAN_BYTES + (b->in_frame && b->fb.compression == PLP_COMP_RLD565 ? 1u : 0u);
        if (h->length < min || h->length > PLP_MAX_PAYLOAD)
            code = PLP_E_LENGTH;
        break;
    }
    default:
        code = PLP_E_TYPE;
        break;
    }
    if (code == PLP_OK && h->type != PLP_FRAME_BEGIN && !b->in_frame)
        code = PLP_E_NO_BEGIN;
    if (code == PLP_OK && h->type == PLP_SPAN && !b->spans_left)
        code = PLP_E_LINE; /* a span the current line did not announce */
    if ((code == PLP_E_TYPE || code == PLP_E_LENGTH) && (lost || h->length > PLP_MAX_PAYLOAD)) {
        /* A header that makes no sense while resynchronising is more
         * garbage; one with a length no message has is not trusted to skip
         * by. Either way drop the 'P' and scan on from the byte after it,
         * where a real header may start (7 bytes cannot complete a header,
         * so this does not recurse further). */
        uint8_t again[PLP_HDR_BYTES - 1];
        unsigned i;
        if (!lost)
            plb__fail(b, code);
        memcpy(again, b->hdr + 1, sizeof again);
        h->magic = 0;
        b->hdr_n = 0;
        b->st.errors[0]++;
        for (i = 0; i < sizeof again; i++)
            plb__hdr_byte(b, again[i]);
        return;
    }
    if (code == PLP_OK) {
        if (h->type == PLP_FRAME_BEGIN && b->in_frame)
            plb__fail(b, PLP_E_TRUNCATED); /* and the new frame starts */
        return;
    }
    plb__fail(b, code);
    h->type = PLB__SKIP; /* a plausible length: skip the payload by it */
}

/* The whole payload is in. */
static void plb__msg_end(plb_t *b)
{
    switch (b->cur.type) {
    case PLP_FRAME_BEGIN:
        plb__on_frame_begin(b);
        break;
    case PLP_LINE:
        plb__on_line(b);
        break;
    case PLP_FRAME_END:
        plb__on_frame_end(b);
        break;
    case PLP_SPAN:
        if (b->span_done != b->span_len)
            plb__fail(b, PLP_E_SPAN); /* RLD565 stream ended early */
        else
            plb__span_done(b);
        break;
    default:
        break;
    }
    b->hdr_n = 0;
}

/* Payload bytes of the current message; returns how many of p[0..n) it took. */
static size_t plb__payload(plb_t *b, const uint8_t *p, size_t n)
{
    uint32_t left = b->cur.length - b->got;
    size_t k = n < left ? n : left;
    if (b->cur.type == PLB__SKIP) {
        b->st.errors[0] += (uint32_t)k;
    } else if (b->cur.type != PLP_SPAN || b->fixed_n < PLP_SPAN_BYTES) {
        /* the fixed fields (all of FRAME_BEGIN, LINE, FRAME_END; SPAN's x, length) */
        uint32_t want = (b->cur.type == PLP_SPAN ? PLP_SPAN_BYTES : b->cur.length) - b->fixed_n;
        if (k > want)
            k = want;
        PLB_ASSERT(b->fixed_n + k <= sizeof b->fixed);
        memcpy(b->fixed + b->fixed_n, p, k);
        b->fixed_n += (uint32_t)k;
        if (b->cur.type == PLP_SPAN && b->fixed_n == PLP_SPAN_BYTES && plb__on_span(b))
            b->cur.type = PLB__SKIP;
    } else if (b->fb.compression == PLP_COMP_NONE) {
        uint32_t room = plb__pix_cap(b) - b->pix_n;
        if (k > room)
            k = room;
        memcpy(b->pix + b->pix_n, p, k);
        b->pix_n += (uint32_t)k;
        b->span_done = (uint16_t)((b->got + k - PLP_SPAN_BYTES) / plb__bpp(b));
        if (b->pix_n == plb__pix_cap(b))
            plb__pix_flush(b);
    } else {
        size_t i;
        for (i = 0; i < k; i++) {
            if (plb__rld_byte(b, p[i])) {
                b->cur.type = PLB__SKIP;
                k = i + 1;
                break;
            }
        }
    }
    b->got += (uint32_t)k;
    if (b->got == b->cur.length)
        plb__msg_end(b);
    return k;
}

/* A byte outside any message that does not start a header: dropped. */
static void plb__lost(plb_t *b)
{
    if (b->cur.magic == PLP_MAGIC) {
        plb__fail(b, PLP_E_MAGIC);
        b->cur.magic = 0;
    }
    b->st.errors[0]++;
    b->hdr_n = 0;
}

static void plb__hdr_byte(plb_t *b, uint8_t c)
{
    if (b->hdr_n == 1 && c != PLB__MAGIC1)
        plb__lost(b); /* the 'P' before did not start a header */
    if (b->hdr_n == 0) {
        if (c == PLB__MAGIC0)
            b->hdr[b->hdr_n++] = c;
        else
            plb__lost(b);
        return;
    }
    b->hdr[b->hdr_n++] = c;
    if (b->hdr_n == PLP_HDR_BYTES) {
        plb__msg_begin(b);
        if (b->hdr_n == PLP_HDR_BYTES && b->got == 0 && b->cur.length == 0)
            plb__msg_end(b); /* nothing to wait for (only refused messages) */
    }
}

void plb_feed(plb_t *b, const uint8_t *data, size_t n)
{
    size_t i = 0;
    if (!data)
        return;
    while (i < n) {
        if (b->hdr_n < PLP_HDR_BYTES)
            plb__hdr_byte(b, data[i++]);
        else
            i += plb__payload(b, data + i, n - i);
    }
}

/* ---- init, reset, control ---- */

static void plb__reset(plb_t *b)
{
    plb__frame_drop(b);
    b->hdr_n = 0;
    memset(&b->cur, 0, sizeof b->cur);
    b->cur.magic = PLP_MAGIC; /* in sync: the next byte should start a header */
    b->got = 0;
    b->fixed_n = 0;
    b->pix_n = 0;
    b->line_y = -1;
    b->spans_left = 0;
    b->next_x = b->next_row = b->next_col = 0;
    b->crc = 0;
    b->span_x = b->span_len = b->span_done = 0;
    b->prev565 = 0;
    b->tok = b->tok_left = b->lit_n = 0;
    memset(&b->st, 0, sizeof b->st);
}

void plb_init(plb_t *b, const plb_config_t *cfg, const plb_display_t *disp, void *ctx)
{
    memset(b, 0, sizeof *b);
    b->cfg = *cfg;
    /* advertise and accept only what this core implements */
    b->cfg.formats &= (uint8_t)(1u << PLP_FMT_RGB565 | 1u << PLP_FMT_RGB888);
    b->cfg.features &= (uint8_t)PLP_FEAT_RLD565;
    b->disp = disp;
    b->ctx = ctx;
    plb__reset(b);
}

int plb_control(plb_t *b, uint8_t request, uint8_t *out, uint16_t cap)
{
    uint8_t buf[PLP_STATUS_BYTES];
    size_t n, i;
    switch (request) {
    case PLP_REQ_GET_INFO:
        plp_put32(buf, PLP_INFO_MAGIC);
        plp_put16(buf + 4, PLP_VERSION);
        plp_put16(buf + 6, b->cfg.width);
        plp_put16(buf + 8, b->cfg.height);
        buf[10] = b->cfg.formats;
        buf[11] = b->cfg.features;
        plp_put32(buf + 12, b->cfg.max_transfer);
        plp_put32(buf + 16, 0);
        n = PLP_INFO_BYTES;
        break;
    case PLP_REQ_GET_STATUS:
        plp_put32(buf, b->st.frames_shown);
        plp_put32(buf + 4, b->st.last_crc);
        for (i = 0; i < PLP_E_COUNT; i++)
            plp_put32(buf + 8 + 4 * i, b->st.errors[i]);
        plp_put16(buf + 8 + 4 * PLP_E_COUNT, b->st.last_error);
        plp_put16(buf + 10 + 4 * PLP_E_COUNT, 0);
        n = PLP_STATUS_BYTES;
        break;
    case PLP_REQ_RESET:
        plb__reset(b);
        return 0;
    default:
        return -1;
    }
    if (!out)
        cap = 0;
    if (n > cap)
        n = cap;
    if (n)
        memcpy(out, buf, n);
    return (int)n;
}
