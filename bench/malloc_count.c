/*
 * malloc_count.c - an LD_PRELOAD shim that counts heap calls of a running
 * process, for the daemon's resources benchmark (bench/daemon/run.sh,
 * docs/resources.md).  Not part of any product; Linux + glibc only.
 *
 *   LD_PRELOAD=.../libmalloc_count.so MALLOC_COUNT_FILE=/tmp/x.cnt \
 *   [MALLOC_COUNT_TRACE=/tmp/x.trace] selfcald ...
 *
 * Counts malloc, calloc, realloc (and reallocarray), free of a non-NULL
 * pointer, posix_memalign, aligned_alloc, memalign / valloc / pvalloc, the
 * bytes asked for, and the allocations made on the main thread (tid ==
 * pid) and on other threads, in a 4 KiB file MALLOC_COUNT_FILE mapped
 * shared, so that another process reads the counters at any moment without
 * touching the counted one (bench/daemon/mcount.py; layout: struct
 * mc_page below, native 64-bit words).
 *
 * It also keeps the heap bytes in use (malloc_usable_size of what is
 * allocated and not freed) and their maximum.
 *
 * Backtraces: while the page's word trace_left is > 0 (another process
 * writes it), each allocation decrements it and appends its call stack to
 * MALLOC_COUNT_TRACE; so does every allocation of MALLOC_COUNT_BIG bytes
 * or more (the contributors to the peak).  As text: a line "alloc KIND
 * SIZE tid=TID mono=CLOCK_MONOTONIC_S", then one frame a line, "  MODULE +0xOFFSET" with
 * OFFSET relative to the module's load address and already minus one (a
 * return address points after the call), ready for addr2line -e MODULE.
 *
 * Why dlsym(RTLD_NEXT): the real allocator is found at first use; glibc's
 * dlsym may itself call calloc, which is then served from a static
 * bootstrap buffer (never freed; free() ignores pointers into it).  A
 * thread-local guard keeps calls made from inside the shim (backtrace()
 * loading libgcc_s, dladdr) out of the counts.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <execinfo.h>
#include <fcntl.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

/* glibc's obsolete allocators: declared in <malloc.h>, prototyped here to
 * keep that header (and its hooks) out */
void *memalign(size_t al, size_t n);
void *pvalloc(size_t n);
size_t malloc_usable_size(void *p);

#define MC_MAGIC 0x31544e434f4c4c41ULL /* "ALLOCNT1" little-endian */
#define MC_FRAMES 24

/* the shared page; words only, so that any reader can unpack it */
struct mc_page {
    uint64_t magic;
    uint64_t pid;
    uint64_t n_malloc, n_calloc, n_realloc, n_free;
    uint64_t n_posix_memalign, n_aligned_alloc, n_memalign;
    uint64_t bytes;
    uint64_t main_allocs, other_allocs;
    uint64_t trace_left;       /* written by the reader: backtraces wanted */
    uint64_t traces;           /* backtraces written */
    uint64_t live, peak;       /* heap bytes in use (malloc_usable_size), its maximum */
    uint64_t big;              /* allocations of MALLOC_COUNT_BIG bytes or more */
};

typedef void *(*malloc_fn)(size_t);
typedef void *(*calloc_fn)(size_t, size_t);
typedef void *(*realloc_fn)(void *, size_t);
typedef void (*free_fn)(void *);
typedef int (*pmemalign_fn)(void **, size_t, size_t);
typedef void *(*aligned_fn)(size_t, size_t);

static struct {
    malloc_fn malloc;
    calloc_fn calloc;
    realloc_fn realloc;
    free_fn free;
    pmemalign_fn posix_memalign;
    aligned_fn aligned_alloc, memalign;
    malloc_fn valloc, pvalloc;
} real;

static struct mc_page local_page;
static struct mc_page *pg = &local_page;
static int trace_fd = -1;
static uint64_t big_size = (uint64_t)-1;
static int resolving;

static __thread int in_shim __attribute__((tls_model("initial-exec")));

/* bootstrap buffer for the calls made while dlsym runs */
static unsigned char boot[16384] __attribute__((aligned(16)));
static size_t boot_used;

static void *
boot_alloc(size_t n)
{
    size_t a = (n + 15) & ~(size_t)15;
    void *p;
    if (a > sizeof boot - boot_used)
        return NULL;
    p = boot + boot_used;
    boot_used += a;
    memset(p, 0, n);
    return p;
}

static int
is_boot(const void *p)
{
    return (const unsigned char *)p >= boot && (const unsigned char *)p < boot + sizeof boot;
}

static void
sym(void *dst, const char *name)
{
    void *p = dlsym(RTLD_NEXT, name);
    memcpy(dst, &p, sizeof p); /* object -> function pointer, POSIX style */
}

static void
resolve(void)
{
    if (real.malloc || resolving)
        return;
    resolving = 1;
    sym(&real.calloc, "calloc");
    sym(&real.realloc, "realloc");
    sym(&real.free, "free");
    sym(&real.posix_memalign, "posix_memalign");
    sym(&real.aligned_alloc, "aligned_alloc");
    sym(&real.memalign, "memalign");
    sym(&real.valloc, "valloc");
    sym(&real.pvalloc, "pvalloc");
    sym(&real.malloc, "malloc");
    resolving = 0;
}

static void
put(const char *s)
{
    size_t n = strlen(s);
    while (n > 0) {
        ssize_t k = write(trace_fd, s, n);
        if (k <= 0)
            return;
        s += k;
        n -= (size_t)k;
    }
}

/* one backtrace, if the reader asked for more */
static void
maybe_trace(const char *kind, size_t size)
{
    void *fr[MC_FRAMES];
    char line[600];
    struct timespec ts;
    uint64_t left = __atomic_load_n(&pg->trace_left, __ATOMIC_RELAXED);
    int n, i;
    if (trace_fd < 0)
        return;
    if ((uint64_t)size >= big_size) {
        __atomic_fetch_add(&pg->big, 1, __ATOMIC_RELAXED);
    } else {
        if (left == 0)
            return;
        /* claim one: another thread may race for the last */
        while (left > 0 && !__atomic_compare_exchange_n(&pg->trace_left, &left, left - 1, 0,
                                                        __ATOMIC_RELAXED, __ATOMIC_RELAXED))
            ;
        if (left == 0)
            return;
    }
    n = backtrace(fr, MC_FRAMES);
    clock_gettime(CLOCK_MONOTONIC, &ts);
    snprintf(line, sizeof line, "alloc %s %zu tid=%ld mono=%.6f\n", kind, size,
             (long)syscall(SYS_gettid), (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec);
    put(line);
    for (i = 2; i < n; i++) { /* 0 = maybe_trace, 1 = the hook */
        Dl_info di;
        uintptr_t a = (uintptr_t)fr[i] - 1;
        if (dladdr(fr[i], &di) && di.dli_fname)
            snprintf(line, sizeof line, "  %s +0x%lx %s\n", di.dli_fname,
                     (unsigned long)(a - (uintptr_t)di.dli_fbase),
                     di.dli_sname ? di.dli_sname : "?");
        else
            snprintf(line, sizeof line, "  ? +0x%lx ?\n", (unsigned long)a);
        put(line);
    }
    put("end\n");
    __atomic_fetch_add(&pg->traces, 1, __ATOMIC_RELAXED);
}

/* heap bytes in use: + on allocation, - on free, and the maximum */
static void
live_add(void *p)
{
    uint64_t v, m;
    if (!p || is_boot(p))
        return;
    v = __atomic_add_fetch(&pg->live, (uint64_t)malloc_usable_size(p), __ATOMIC_RELAXED);
    m = __atomic_load_n(&pg->peak, __ATOMIC_RELAXED);
    while (v > m && !__atomic_compare_exchange_n(&pg->peak, &m, v, 0, __ATOMIC_RELAXED,
                                                 __ATOMIC_RELAXED))
        ;
}

static void
live_sub(void *p)
{
    if (p && !is_boot(p))
        __atomic_fetch_sub(&pg->live, (uint64_t)malloc_usable_size(p), __ATOMIC_RELAXED);
}

/* count one allocation; 1 if it is the shim's own (not counted) */
static int
count(uint64_t *which, size_t size, const char *kind)
{
    if (in_shim)
        return 1;
    in_shim = 1;
    __atomic_fetch_add(which, 1, __ATOMIC_RELAXED);
    __atomic_fetch_add(&pg->bytes, (uint64_t)size, __ATOMIC_RELAXED);
    if ((long)syscall(SYS_gettid) == (long)getpid())
        __atomic_fetch_add(&pg->main_allocs, 1, __ATOMIC_RELAXED);
    else
        __atomic_fetch_add(&pg->other_allocs, 1, __ATOMIC_RELAXED);
    maybe_trace(kind, size);
    in_shim = 0;
    return 0;
}

__attribute__((constructor)) static void
mc_init(void)
{
    const char *path = getenv("MALLOC_COUNT_FILE"), *tpath = getenv("MALLOC_COUNT_TRACE");
    const char *big = getenv("MALLOC_COUNT_BIG");
    void *fr[4];
    resolve();
    in_shim = 1;
    if (path && path[0]) {
        int fd = open(path, O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        void *m = MAP_FAILED;
        if (fd >= 0 && ftruncate(fd, 4096) == 0)
            m = mmap(NULL, 4096, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
        if (fd >= 0)
            close(fd);
        if (m != MAP_FAILED) {
            memcpy(m, pg, sizeof *pg); /* what was counted before this */
            pg = m;
        }
    }
    if (big && big[0])
        big_size = (uint64_t)strtoull(big, NULL, 10);
    if (tpath && tpath[0])
        trace_fd = open(tpath, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
    /* the first backtrace() loads libgcc_s (and allocates): do it now */
    (void)backtrace(fr, 4);
    pg->pid = (uint64_t)getpid();
    __atomic_store_n(&pg->magic, MC_MAGIC, __ATOMIC_RELEASE);
    in_shim = 0;
}

void *
malloc(size_t n)
{
    void *p;
    resolve();
    if (!real.malloc)
        return boot_alloc(n);
    count(&pg->n_malloc, n, "malloc");
    p = real.malloc(n);
    live_add(p);
    return p;
}

void *
calloc(size_t a, size_t b)
{
    void *p;
    resolve();
    if (!real.calloc)
        return b && a > (size_t)-1 / b ? NULL : boot_alloc(a * b);
    count(&pg->n_calloc, a * b, "calloc");
    p = real.calloc(a, b);
    live_add(p);
    return p;
}

void *
realloc(void *p, size_t n)
{
    void *q;
    size_t old;
    resolve();
    if (!real.realloc)
        return NULL;
    if (is_boot(p)) { /* a bootstrap block grows into a real one */
        size_t room = (size_t)(boot + sizeof boot - (unsigned char *)p);
        q = malloc(n);
        if (q)
            memcpy(q, p, n < room ? n : room);
        return q;
    }
    old = p ? malloc_usable_size(p) : 0;
    count(&pg->n_realloc, n, "realloc");
    q = real.realloc(p, n);
    if (q || n == 0) { /* moved or resized (or freed): the old block is gone */
        __atomic_fetch_sub(&pg->live, (uint64_t)old, __ATOMIC_RELAXED);
        live_add(q);
    }
    return q;
}

void *
reallocarray(void *p, size_t a, size_t b)
{
    if (b && a > (size_t)-1 / b) {
        errno = ENOMEM;
        return NULL;
    }
    return realloc(p, a * b);
}

void
free(void *p)
{
    if (!p || is_boot(p))
        return;
    resolve();
    if (!in_shim)
        __atomic_fetch_add(&pg->n_free, 1, __ATOMIC_RELAXED);
    live_sub(p);
    if (real.free)
        real.free(p);
}

int
posix_memalign(void **out, size_t al, size_t n)
{
    int r;
    resolve();
    if (!real.posix_memalign)
        return ENOMEM;
    count(&pg->n_posix_memalign, n, "posix_memalign");
    r = real.posix_memalign(out, al, n);
    if (r == 0)
        live_add(*out);
    return r;
}

void *
aligned_alloc(size_t al, size_t n)
{
    resolve();
    if (!real.aligned_alloc)
        return NULL;
    count(&pg->n_aligned_alloc, n, "aligned_alloc");
    {
        void *p = real.aligned_alloc(al, n);
        live_add(p);
        return p;
    }
}

void *
memalign(size_t al, size_t n)
{
    resolve();
    if (!real.memalign)
        return NULL;
    count(&pg->n_memalign, n, "memalign");
    {
        void *p = real.memalign(al, n);
        live_add(p);
        return p;
    }
}

void *
valloc(size_t n)
{
    resolve();
    if (!real.valloc)
        return NULL;
    count(&pg->n_memalign, n, "valloc");
    {
        void *p = real.valloc(n);
        live_add(p);
        return p;
    }
}

void *
pvalloc(size_t n)
{
    resolve();
    if (!real.pvalloc)
        return NULL;
    count(&pg->n_memalign, n, "pvalloc");
    {
        void *p = real.pvalloc(n);
        live_add(p);
        return p;
    }
}
