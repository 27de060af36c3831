/*
 * The few system calls newlib needs for the PIL node's stdio and strtod: output to the node's
 * log (PIL_LOG frames), a heap for stdio's buffers from the end of .bss, and failing stubs for
 * the rest. The flight library itself needs none of this (docs/pil.md).
 */
#include <errno.h>
#include <stdint.h>
#include <sys/stat.h>

#include "board.h"

int pil_log_write(const char *text, int n);

int _write(int fd, const char *buf, int n);
int _read(int fd, char *buf, int n);
int _close(int fd);
int _fstat(int fd, struct stat *st);
int _isatty(int fd);
int _lseek(int fd, int offset, int whence);
void *_sbrk(int increment);
int _kill(int pid, int sig);
int _getpid(void);
void _exit(int status);

extern char __heap_start[];
extern char __heap_end[];

int _write(int fd, const char *buf, int n)
{
    (void)fd;
    return pil_log_write(buf, n);
}

int _read(int fd, char *buf, int n)
{
    (void)fd;
    (void)buf;
    (void)n;
    return 0;
}

int _close(int fd)
{
    (void)fd;
    return -1;
}

int _fstat(int fd, struct stat *st)
{
    (void)fd;
    st->st_mode = S_IFCHR;
    return 0;
}

int _isatty(int fd)
{
    (void)fd;
    return 1;
}

int _lseek(int fd, int offset, int whence)
{
    (void)fd;
    (void)offset;
    (void)whence;
    return 0;
}

void *_sbrk(int increment)
{
    /* linker symbols are addresses, not objects: the heap's room as integers */
    static uintptr_t brk = 0U;
    uintptr_t prev;
    if (brk == 0U) {
        brk = (uintptr_t)__heap_start;
    }
    if ((increment < 0) || (((uintptr_t)__heap_end - brk) < (uintptr_t)increment)) {
        errno = ENOMEM;
        return (void *)-1;
    }
    prev = brk;
    brk += (uintptr_t)increment;
    return (void *)prev;
}

int _kill(int pid, int sig)
{
    (void)pid;
    (void)sig;
    errno = EINVAL;
    return -1;
}

int _getpid(void) { return 1; }

void _exit(int status) { board_exit(status); }
