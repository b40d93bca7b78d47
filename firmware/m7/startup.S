/* Cortex-M7 reset: vector table and Reset_Handler (mps2-an500 / any M7 with FPv5).
   In assembly because the FPU must be enabled before the first floating-point instruction,
   which compiled code could issue anywhere. */
  .syntax unified
  .thumb

  .section .isr_vector, "a", %progbits
  .global evade_vector_table
evade_vector_table:
  .word _estack               /* initial stack pointer */
  .word Reset_Handler
  .word Fault_Handler         /* NMI */
  .word Fault_Handler         /* HardFault */
  .word Fault_Handler         /* MemManage */
  .word Fault_Handler         /* BusFault */
  .word Fault_Handler         /* UsageFault */
  .word 0, 0, 0, 0
  .word Fault_Handler         /* SVCall */
  .word Fault_Handler         /* DebugMonitor */
  .word 0
  .word Fault_Handler         /* PendSV */
  .word SysTick_Handler

  .section .text.Reset_Handler, "ax", %progbits
  .global Reset_Handler
  .type Reset_Handler, %function
  .thumb_func
Reset_Handler:
  /* CPACR: full access to CP10/CP11 (the FPU). FPSCR keeps its reset value: round to nearest,
     no flush-to-zero, no default NaN (docs/arithmetic.md). */
  ldr r0, =0xE000ED88
  ldr r1, [r0]
  orr r1, r1, #(0xF << 20)
  str r1, [r0]
  dsb
  isb
  /* .data: copy the initial values from flash. */
  ldr r0, =_sdata
  ldr r1, =_edata
  ldr r2, =_sidata
1:
  cmp r0, r1
  bhs 2f
  ldr r3, [r2], #4
  str r3, [r0], #4
  b 1b
2:
  /* .bss: zero. */
  ldr r0, =_sbss
  ldr r1, =_ebss
  movs r3, #0
3:
  cmp r0, r1
  bhs 4f
  str r3, [r0], #4
  b 3b
4:
  /* Paint the stack (nothing is on it yet) so the high-water mark can be measured. */
  ldr r0, =_sstack
  ldr r1, =_estack
  ldr r3, =0x5AC35AC3
5:
  cmp r0, r1
  bhs 6f
  str r3, [r0], #4
  b 5b
6:
  bl main
  bl board_exit
  b .
  .size Reset_Handler, . - Reset_Handler
