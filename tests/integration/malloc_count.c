/* malloc_count.c — an LD_PRELOAD shim that proves vibrod allocates nothing
 * once it is running.  It counts heap allocations from the first READY=1
 * that vibrod sends to systemd until the process exits, and writes
 * "before_ready=N after_ready=M" to $VIBRO_MALLOC_REPORT at exit.
 * It wraps glibc's own entry points (__libc_malloc ...) rather than dlsym,
 * which itself allocates. */
#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t m);
extern void *__libc_realloc(void *p, size_t n);
extern void *__libc_memalign(size_t a, size_t n);

static atomic_int armed;
static atomic_ulong before, after;

static void count(void)
{
	if (atomic_load(&armed))
		atomic_fetch_add(&after, 1);
	else
		atomic_fetch_add(&before, 1);
}

void *malloc(size_t n)
{
	count();
	return __libc_malloc(n);
}

void *calloc(size_t n, size_t m)
{
	count();
	return __libc_calloc(n, m);
}

void *realloc(void *p, size_t n)
{
	count();
	return __libc_realloc(p, n);
}

int posix_memalign(void **p, size_t a, size_t n)
{
	count();
	*p = __libc_memalign(a, n);
	return *p ? 0 : 12;
}

void *aligned_alloc(size_t a, size_t n)
{
	count();
	return __libc_memalign(a, n);
}

/* libsystemd's sd_notify, seen through the PLT: arm on READY=1.  The real
 * one is looked up lazily from the next object in the search order. */
#include <dlfcn.h>
int sd_notify(int unset_environment, const char *state);
int sd_notify(int unset_environment, const char *state)
{
	static int (*real)(int, const char *);
	if (!real)
		real = (int (*)(int, const char *))dlsym(RTLD_NEXT, "sd_notify");
	int rc = real ? real(unset_environment, state) : 0;
	if (state && strstr(state, "READY=1"))
		atomic_store(&armed, 1);
	return rc;
}

__attribute__((destructor)) static void report(void)
{
	const char *path = getenv("VIBRO_MALLOC_REPORT");
	FILE *f;
	atomic_store(&armed, 0);
	if (!path || !(f = fopen(path, "w")))
		return;
	fprintf(f, "before_ready=%lu after_ready=%lu\n", atomic_load(&before), atomic_load(&after));
	fclose(f);
}
