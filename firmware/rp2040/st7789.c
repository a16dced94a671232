/* st7789.c - ST7789 over SPI0, polled.
 *
 * Init sequence (ST7789VW datasheet, section 9):
 *   hardware reset: RST low 10 us, high, wait 120 ms
 *   SWRESET 0x01, wait 150 ms
 *   SLPOUT 0x11, wait 120 ms (sleep-out settling before more commands)
 *   COLMOD 0x3A 0x55 (16-bit RGB565 interface and panel format)
 *   MADCTL 0x36 <orientation> (lcd_panel.h)
 *   INVON 0x21 (IPS panels of these boards need inversion for true colours)
 *   CASET/RASET to the whole panel, RAMWR of black (the panel starts black)
 *   NORON 0x13, wait 10 ms
 *   DISPON 0x29, wait 10 ms; backlight on
 *
 * A command is a byte with DC low; its parameters follow with DC high. The
 * SPI FIFO is drained (BSY clear) before DC changes. CS stays low from a
 * window to st_end(). Pixels go out as 16-bit SPI frames (MSB first: the
 * same bytes as two 8-bit frames, high byte first) to halve the FIFO writes;
 * commands and parameters as 8-bit frames. The frame size is changed with the
 * SPI disabled and idle (PL022 TRM 3.3.1).
 *
 * The drawing queue (st_q_*): after init every window goes through a queue
 * of jobs, each a RAMWR window (or a continuation of the open one) and its
 * pixels, which DMA channel ST_DMA_CH moves to SPI0's data register, paced by
 * SPI0's TX DREQ (one halfword per 16-bit frame, as the FIFO takes them).
 * Pixels wait in a ring of ST_RING_PX RGB565 values; a fill reads one value
 * again and again (no read increment). So the CPU queues a span or a clear
 * and goes back to USB, parsing and the CRC while the wire drains the queue.
 * st_q_pump() starts the next job once the channel and, before a new window,
 * the SPI are idle: a window's CASET/RASET/RAMWR bytes go out from the CPU
 * (DC must change between them, with the FIFO drained). The channel raises
 * DMA_IRQ_0 at the end of each job, which wakes the main loop.
 */
#include "st7789.h"

#include "hw.h"
#include "lcd_panel.h"

#define ST_SWRESET 0x01u
#define ST_SLPOUT 0x11u
#define ST_NORON 0x13u
#define ST_INVON 0x21u
#define ST_DISPON 0x29u
#define ST_CASET 0x2Au
#define ST_RASET 0x2Bu
#define ST_RAMWR 0x2Cu
#define ST_MADCTL 0x36u
#define ST_COLMOD 0x3Au

static uint32_t st__bits = 8; /* current SPI frame size */

static void st__drain(void)
{
    while (RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_BSY) {
    }
    /* we never read: drop what the RX FIFO caught and clear its overrun */
    while (RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_RNE)
        (void)RP_REG(SPI_DR(SPI0_BASE));
    RP_REG(SPI_ICR(SPI0_BASE)) = 1u;
}

static void st__frame_bits(uint32_t bits)
{
    if (bits == st__bits)
        return;
    st__drain();
    RP_REG(SPI_CR1(SPI0_BASE)) = 0;
    RP_REG(SPI_CR0(SPI0_BASE)) = PLB_SPI_SCR << 8 | (bits - 1u); /* mode 0, Motorola */
    RP_REG(SPI_CR1(SPI0_BASE)) = SPI_CR1_SSE;
    st__bits = bits;
}

static inline __attribute__((always_inline)) void st__byte(uint32_t v)
{
    while (!(RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_TNF)) {
    }
    RP_REG(SPI_DR(SPI0_BASE)) = v;
}

static void st__cmd(uint8_t cmd, const uint8_t *arg, uint32_t n)
{
    st__frame_bits(8);
    st__drain();
    hw_gpio_put(PLB_PIN_CS, 0);
    hw_gpio_put(PLB_PIN_DC, 0);
    st__byte(cmd);
    st__drain();
    hw_gpio_put(PLB_PIN_DC, 1);
    while (n--)
        st__byte(*arg++);
}

void st_window(uint16_t x0, uint16_t y0, uint16_t x1, uint16_t y1)
{
    uint8_t a[4];
    x0 = (uint16_t)(x0 + PLB_PANEL_XOFF);
    x1 = (uint16_t)(x1 + PLB_PANEL_XOFF);
    y0 = (uint16_t)(y0 + PLB_PANEL_YOFF);
    y1 = (uint16_t)(y1 + PLB_PANEL_YOFF);
    a[0] = (uint8_t)(x0 >> 8), a[1] = (uint8_t)x0, a[2] = (uint8_t)(x1 >> 8), a[3] = (uint8_t)x1;
    st__cmd(ST_CASET, a, 4);
    a[0] = (uint8_t)(y0 >> 8), a[1] = (uint8_t)y0, a[2] = (uint8_t)(y1 >> 8), a[3] = (uint8_t)y1;
    st__cmd(ST_RASET, a, 4);
    st__cmd(ST_RAMWR, 0, 0);
}

void st_fill565(uint16_t c, uint32_t n)
{
    volatile uint32_t *dr = &RP_REG(SPI_DR(SPI0_BASE));
    st__frame_bits(16);
    /* the FIFO holds 8 frames: once it is empty (TFE), 8 writes need no check */
    for (; n >= 8; n -= 8) {
        while (!(RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_TFE)) {
        }
        dr[0] = c, dr[0] = c, dr[0] = c, dr[0] = c;
        dr[0] = c, dr[0] = c, dr[0] = c, dr[0] = c;
    }
    while (n--)
        st__byte(c);
}

/* ---- the drawing queue ---- */

typedef struct st_job {
    uint16_t x0, y0, x1, y1; /* the window (panel coordinates), unless cont */
    uint32_t n;              /* pixels */
    uint32_t src;            /* first ring index, or ST_FILL: n copies of colour */
    uint16_t colour;
    uint8_t cont;            /* continues the open RAMWR: no window */
    uint8_t pad;
} st_job_t;

#define ST_FILL 0xffffffffu

typedef struct st_q {
    st_job_t job[ST_JOBS];
    uint32_t head, n;      /* oldest job, jobs queued */
    uint32_t started;      /* the oldest job is on the DMA */
    uint32_t ring_head;    /* next free ring index */
    uint32_t ring_tail;    /* oldest ring index in use */
    uint32_t ring_jobs;    /* queued jobs holding ring pixels */
    uint32_t new_job;      /* st_q_pixels made a job that st_q_commit queues */
    uint16_t ring[ST_RING_PX];
    st_q_stats_t stats;
} st_q_t;

static st_q_t st__q;

static void st__job_start(st_job_t *j)
{
    uint32_t ctrl = DMA_CTRL_EN | DMA_CTRL_SIZE_HALFWORD | DMA_CTRL_CHAIN_TO(ST_DMA_CH) | DMA_CTRL_TREQ(DREQ_SPI0_TX);
    if (!j->cont) {
        st_window(j->x0, j->y0, j->x1, j->y1);
        st__frame_bits(16);
    }
    if (j->src == ST_FILL) {
        RP_REG(DMA_READ_ADDR(ST_DMA_CH)) = (uint32_t)(uintptr_t)&j->colour;
    } else {
        RP_REG(DMA_READ_ADDR(ST_DMA_CH)) = (uint32_t)(uintptr_t)&st__q.ring[j->src];
        ctrl |= DMA_CTRL_INCR_READ;
    }
    RP_REG(DMA_WRITE_ADDR(ST_DMA_CH)) = SPI_DR(SPI0_BASE);
    RP_REG(DMA_TRANS_COUNT(ST_DMA_CH)) = j->n;
    RP_REG(DMA_CTRL_TRIG(ST_DMA_CH)) = ctrl;
    st__q.stats.jobs++;
    st__q.stats.pixels += j->n;
}

void st_q_pump(void)
{
    st_q_t *q = &st__q;
    for (;;) {
        if (q->started) {
            if (RP_REG(DMA_CTRL_TRIG(ST_DMA_CH)) & DMA_CTRL_BUSY)
                return;
            RP_REG(DMA_INTR) = 1u << ST_DMA_CH;
            st_job_t *j = &q->job[q->head];
            if (j->src != ST_FILL) {
                /* (the ring restarts at 0 only in st__ring_alloc: an
                 * allocation may be outstanding here) */
                q->ring_tail = j->src + j->n;
                q->ring_jobs--;
            }
            q->head = (q->head + 1u) % ST_JOBS;
            q->n--;
            q->started = 0;
        }
        if (!q->n)
            return; /* CS stays low and RAMWR open: a continuation may follow */
        st__job_start(&q->job[q->head]);
        q->started = 1;
    }
}

int st_q_busy(void)
{
    return st__q.n != 0;
}

int st_q_ready(void)
{
    /* the oldest job has finished, so pump has work */
    return st__q.n && !(RP_REG(DMA_CTRL_TRIG(ST_DMA_CH)) & DMA_CTRL_BUSY);
}

void st_q_flush(void)
{
    while (st__q.n)
        st_q_pump();
}

const st_q_stats_t *st_q_stats(void)
{
    return &st__q.stats;
}

/* A free job slot, waiting for the wire if the queue is full. */
static st_job_t *st__job_new(void)
{
    st_q_t *q = &st__q;
    while (q->n == ST_JOBS) {
        q->stats.waits++;
        st_q_pump();
    }
    return &q->job[(q->head + q->n) % ST_JOBS];
}

static void st__job_push(void)
{
    st__q.n++;
    st_q_pump(); /* also retires a finished job: the wire never waits for the main loop */
}

void st_q_fill(uint16_t x0, uint16_t y0, uint16_t x1, uint16_t y1, uint16_t c)
{
    st_job_t *j = st__job_new();
    j->x0 = x0, j->y0 = y0, j->x1 = x1, j->y1 = y1;
    j->n = (uint32_t)(x1 - x0 + 1u) * (uint32_t)(y1 - y0 + 1u);
    j->src = ST_FILL;
    j->colour = c;
    j->cont = 0;
    st__job_push();
}

/* Room for n contiguous ring pixels at ring_head, or at 0 (the tail of the
 * ring left unused); waits for the wire while there is none. */
static uint32_t st__ring_alloc(uint32_t n)
{
    st_q_t *q = &st__q;
    for (;;) {
        if (!q->ring_jobs)
            q->ring_head = q->ring_tail = 0;
        if (q->ring_head >= q->ring_tail) {
            if (ST_RING_PX - q->ring_head >= n)
                return q->ring_head;
            if (q->ring_tail > n || !q->ring_jobs)
                return 0;
        } else if (q->ring_tail - q->ring_head > n) {
            return q->ring_head;
        }
        q->stats.waits++;
        st_q_pump();
    }
}

uint16_t *st_q_pixels(uint16_t x, uint16_t y, uint32_t n, int cont)
{
    st_q_t *q = &st__q;
    uint32_t at = st__ring_alloc(n);
    st_job_t *last = q->n ? &q->job[(q->head + q->n - 1u) % ST_JOBS] : 0;

    q->ring_head = at + n;
    q->new_job = 0;
    /* a continuation of a job not on the DMA yet, right behind it in the
     * ring: that job grows */
    if (cont && last && !(q->n == 1 && q->started) && last->src != ST_FILL && last->src + last->n == at) {
        last->n += n;
        return &q->ring[at];
    }
    st_job_t *j = st__job_new();
    j->x0 = x, j->y0 = y, j->x1 = PLB_PANEL_W - 1u, j->y1 = y;
    j->n = n;
    j->src = at;
    j->colour = 0;
    j->cont = (uint8_t)(cont != 0);
    q->ring_jobs++;
    q->new_job = 1;
    return &q->ring[at];
}

void st_q_commit(void)
{
    if (st__q.new_job)
        st__job_push();
    st__q.new_job = 0;
}

void st_end(void)
{
    st__drain();
    hw_gpio_put(PLB_PIN_CS, 1);
}

/* A command without arguments, finished (st_end), then a wait of us. */
static void st__cmd_wait(uint8_t cmd, uint32_t us)
{
    st__cmd(cmd, 0, 0);
    st_end();
    hw_delay_us(us);
}

void st_init(void)
{
    static const uint8_t colmod = 0x55u, madctl = PLB_PANEL_MADCTL;

    hw_gpio_sio_out(PLB_PIN_CS, 1);
    hw_gpio_sio_out(PLB_PIN_DC, 1);
    hw_gpio_sio_out(PLB_PIN_BL, 0);
    hw_gpio_sio_out(PLB_PIN_RST, 1);
    RP_REG(GPIO_CTRL(PLB_PIN_SCK)) = GPIO_FUNC_SPI;
    RP_REG(GPIO_CTRL(PLB_PIN_MOSI)) = GPIO_FUNC_SPI;

    RP_REG(SPI_CR1(SPI0_BASE)) = 0;
    RP_REG(SPI_CPSR(SPI0_BASE)) = PLB_SPI_CPSDVSR;
    RP_REG(SPI_CR0(SPI0_BASE)) = PLB_SPI_SCR << 8 | 7u; /* mode 0, Motorola, 8 bits */
    RP_REG(SPI_CR1(SPI0_BASE)) = SPI_CR1_SSE;
    RP_REG(SPI_DMACR(SPI0_BASE)) = SPI_DMACR_TXDMAE; /* TX DREQ to the DMA */
    RP_SET(DMA_INTE0) = 1u << ST_DMA_CH;              /* end of a job: DMA_IRQ_0 */

    hw_gpio_put(PLB_PIN_RST, 0);
    hw_delay_us(10);
    hw_gpio_put(PLB_PIN_RST, 1);
    hw_delay_us(120000);

    st__cmd_wait(ST_SWRESET, 150000);
    st__cmd_wait(ST_SLPOUT, 120000);
    st__cmd(ST_COLMOD, &colmod, 1);
    st__cmd(ST_MADCTL, &madctl, 1);
    st__cmd(ST_INVON, 0, 0);
    st_window(0, 0, PLB_PANEL_W - 1, PLB_PANEL_H - 1);
    st_fill565(0, (uint32_t)PLB_PANEL_W * PLB_PANEL_H);
    st__cmd_wait(ST_NORON, 10000);
    st__cmd_wait(ST_DISPON, 10000);
    hw_gpio_put(PLB_PIN_BL, 1);
}
