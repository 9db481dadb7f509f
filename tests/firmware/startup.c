/*
 * Minimal Cortex-M4F startup for QEMU's mps2-an386: a vector table, the FPU enabled in CPACR
 * (else the first float instruction takes a UsageFault, NOCP), .data copied, .bss zeroed,
 * newlib's semihosting (rdimon) opened, main's status returned through SYS_EXIT.
 */
#include <stdint.h>
#include <stdlib.h>

extern int main(void);
extern void initialise_monitor_handles(void);
extern uint32_t __stack_top, __data_load, __data_start, __data_end, __bss_start, __bss_end;

void reset_handler(void);
void fault_handler(void);

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))(&__stack_top), reset_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler,
    fault_handler,
};

void fault_handler(void)
{
    exit(70); /* a fault: the test sees exit status 70 */
}

void reset_handler(void)
{
    volatile uint32_t *const cpacr = (volatile uint32_t *)0xE000ED88u;
    const uint32_t *src = &__data_load;
    uint32_t *dst;
    *cpacr |= 0xFu << 20; /* CP10 and CP11: full access */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    for (dst = &__data_start; dst < &__data_end;) {
        *dst++ = *src++;
    }
    for (dst = &__bss_start; dst < &__bss_end;) {
        *dst++ = 0u;
    }
    initialise_monitor_handles();
    exit(main());
}

void _init(void);
void _fini(void);
void _init(void) {} /* newlib's __libc_init_array/__libc_fini_array call these (no crti.o here) */
void _fini(void) {}
