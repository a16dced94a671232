/* mem.h - the modelled external memory: one shared bus, several ports.
 *
 * A request of N bytes moves beats = ceil(N / bus_bytes) bus beats in
 * bursts = ceil(beats / burst) bursts and occupies the bus for
 *     bursts * latency + beats  cycles.
 * One request is on the bus at a time; pending ports are served round-robin.
 * Each port has at most one request outstanding; the requesting block polls
 * mem_busy() and counts the wait as a stall.
 *
 *  ports:  PATCH  (PS: patch reads, bucket links, written-back subpatches)
 *          SPILL  (SU: stack spills and fills)
 *          FB     (LO: finished lines to the framebuffer)
 */
#ifndef RTL_MEM_H
#define RTL_MEM_H

#include <stdint.h>

#include "counters.h"

typedef enum mem_port { MEM_PATCH = 0, MEM_SPILL, MEM_FB, MEM_NPORTS } mem_port_t;

/* mem_port_stats_t and its counters, MEM_PORT_STATS: counters.h (the stats registry). */

typedef struct mem {
    int bus_bytes, latency, burst;
    struct {
        uint8_t pending;  /* a request is outstanding */
        uint8_t is_write;
        uint32_t bytes;
        uint64_t cycles_left; /* bus cycles still needed once granted */
    } port[MEM_NPORTS];
    int owner;  /* port on the bus, -1 when free */
    int rr;     /* next port to consider */
    uint64_t busy_cycles; /* cycles the bus carried a transfer */
    mem_port_stats_t st[MEM_NPORTS];
} mem_t;

void mem_init(mem_t *m, int bus_bytes, int latency, int burst);
void mem_reset(mem_t *m);
/* Start a transfer on a free port (the caller checks !mem_busy first). */
void mem_request(mem_t *m, mem_port_t p, uint32_t bytes, int is_write);
static inline int mem_busy(const mem_t *m, mem_port_t p) { return m->port[p].pending; }
/* Cycles a transfer of this many bytes holds the bus. */
uint64_t mem_cost(const mem_t *m, uint32_t bytes);
/* One clock: grant the bus if free, advance the transfer on it. A request
 * completes (mem_busy false) after the tick of its last cycle. */
void mem_tick(mem_t *m);

/* Idle-stretch skipping (see rtl.h): ticks from now that complete no transfer
 * and grant nothing, so no port's mem_busy() changes; RTL_QUIET_FOREVER with
 * nothing requested. mem_skip advances k <= mem_quiet() of them at once. */
uint64_t mem_quiet(const mem_t *m);
void mem_skip(mem_t *m, uint64_t k);

extern const char *const mem_port_names[MEM_NPORTS];

#endif
