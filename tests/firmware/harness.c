/* harness.c - the emulator test's log, counter and stack checks (harness.h),
 * on newlib's semihosting library (rdimon). */
#include <unistd.h>
#include "harness.h"
#include "servo/io.h"

void initialise_monitor_handles(void); /* rdimon: opens stdin, stdout, stderr */

typedef char fw_real_is_float[sizeof(poe_real) == 4 ? 1 : -1];

static char line[1024];
static unsigned used; /* sizeof line: it overflowed */

void fw_start(void)
{
    initialise_monitor_handles();
}

static void put(char c)
{
    if (used < sizeof line - 1)
        line[used++] = c;
    else
        used = sizeof line;
}

static void put_text(const char *s)
{
    while (*s)
        put(*s++);
}

void fw_key(const char *key)
{
    used = 0;
    put_text(key);
}

static void put_int(long i)
{
    char digits[24];
    unsigned long u = i < 0 ? 0ul - (unsigned long)i : (unsigned long)i;
    int k = 0;
    do
        digits[k++] = (char)('0' + u % 10);
    while ((u /= 10) != 0);
    if (i < 0)
        put('-');
    while (k > 0)
        put(digits[--k]);
}

/* x in C99's hexadecimal floating notation (printf's %a), which strtod
 * reads back exactly: 0x1.99999ap-4 for 0.1f. */
static void put_hexfloat(float x)
{
    static const char hex[] = "0123456789abcdef";
    union { float f; unsigned u; } v;
    unsigned e, m;
    int k;
    v.f = x;
    e = (v.u >> 23) & 0xFFu;
    m = (v.u & 0x7FFFFFu) << 1; /* 24 bits: six hex digits */
    if (v.u >> 31)
        put('-');
    if (e == 0xFFu) {
        put_text(m ? "nan" : "inf");
        return;
    }
    put_text(e ? "0x1." : "0x0.");
    for (k = 20; k >= 0; k -= 4)
        put(hex[(m >> k) & 0xFu]);
    put('p');
    put_int(e ? (long)e - 127 : (m ? -126 : 0));
}

void fw_uint(unsigned long u)
{
    put(' ');
    put_int((long)u);
}

void fw_reals(const poe_real *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        put(' ');
        put_hexfloat(x[i]);
    }
}

void fw_end(void)
{
    if (used == sizeof line)
        fw_exit(3); /* a line longer than the buffer */
    line[used++] = '\n';
    if (write(1, line, used) != (int)used)
        fw_exit(2);
    used = 0;
}

void fw_exit(int status)
{
    _exit(status);
}

void fw_counter_start(void)
{
    SYST_RVR = 0xFFFFFFu; /* the largest: 24 bits */
    SYST_CVR = 0;
    SYST_CSR = 5;         /* core clock, no interrupt, enable */
}

unsigned fw_counter(void)
{
    return SYST_CVR;
}

unsigned fw_elapsed(unsigned from, unsigned to)
{
    return from >= to ? from - to : from + (SYST_RVR + 1u) - to;
}

/* 2 n instructions: subtract, branch back */
static void burn(unsigned n)
{
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

void fw_calibrate(void)
{
    enum { loops = 20000 };
    unsigned a, b, c, d;
    a = fw_counter();
    b = fw_counter();
    c = fw_counter();
    burn(loops);
    d = fw_counter();
    fw_key("calib");
    fw_uint(2ul * loops);
    fw_uint(fw_elapsed(c, d));
    fw_uint(fw_elapsed(a, b));
    fw_end();
}

poe_real fw_uniform(unsigned *s, poe_real a)
{
    unsigned u = *s;
    u ^= u << 13;
    u ^= u >> 17;
    u ^= u << 5;
    *s = u;
    return a * ((poe_real)(u >> 8) * (poe_real)(2.0 / 16777216.0) - 1);
}

/* The programs other than the servo firmware take no interrupt; the servo
 * firmware's SysTick handler replaces this one. */
__attribute__((weak)) void SysTick_Handler(void)
{
}

#define FW_PAINT 0x5afec0deu
static unsigned *paint_low, *paint_high;

void fw_stack_paint(unsigned bytes)
{
    unsigned *sp, *p;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    paint_high = sp;
    paint_low = sp - bytes / sizeof *sp;
    for (p = paint_low; p < paint_high; ++p)
        *p = FW_PAINT;
}

unsigned fw_stack_depth(void)
{
    const unsigned *p = paint_low;
    while (p < paint_high && *p == FW_PAINT)
        ++p;
    return (unsigned)(paint_high - p) * (unsigned)sizeof *p;
}
