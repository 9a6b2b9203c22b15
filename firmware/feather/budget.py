#!/usr/bin/env python3
"""The Feather STM32F405 build's worst-case CPU budget per sample set (BENCHMARKS.md,
section "Feather STM32F405 board build"): prints the table's rows from the inputs, so that
re-running it with new QEMU figures is one command.

    python3 firmware/feather/budget.py                       # today's QEMU figures
    python3 firmware/feather/budget.py --rice 637 3944 --raw 637 2486
    python3 firmware/feather/budget.py --rice 300 1200 --raw 300 900   # e.g. after H1's work

--rice/--raw TICK MAIN: Cortex-M4 instructions per set under QEMU (`target_work` in
summary.json: tick_ns_per_set, main_ns_per_set; one instruction is one ns there), run 204,
10,000 sets/s, --baud 4000000, blocks of 128. The Feather-only terms below are estimates
(see BENCHMARKS.md); every one is a flag.
"""
import argparse

SYSCLK = 168_000_000


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rice", nargs=2, type=float, default=[637, 3944], metavar=("TICK", "MAIN"))
    ap.add_argument("--raw", nargs=2, type=float, default=[637, 2486], metavar=("TICK", "MAIN"))
    ap.add_argument("--chain-tick", type=float, default=320,
                    help="instructions the Feather adds per set for the DMA chains: TIM3 (decode, re-arm, start, "
                         "hand-over) 217 and SPI3 (`deliver` around Sampler::tick) 92, counted under QEMU's "
                         "netduinoplus2 (the probe build, single-stepped), plus about 10 for the board's "
                         "completion check, which the probe skips")
    ap.add_argument("--cs-isr", type=float, default=28,
                    help="instructions of DMA1_STREAM3 (ADXL375 CS high), once a set (disassembly: 28)")
    ap.add_argument("--tx-isr", type=float, default=104,
                    help="instructions of DMA2_STREAM7 (next downlink run) (disassembly: 104, straight-line upper bound)")
    ap.add_argument("--tx-runs-per-set", type=float, default=1 / 16,
                    help="downlink DMA runs per set (a run per kick at most: the packer kicks once per poll, "
                         "runs are the bytes queued since; 1/16 assumes ~8 runs per 128-set block)")
    ap.add_argument("--irq-cycles", type=float, default=40,
                    help="cycles of exception entry + exit per interrupt: 12 + 10 on the M4 (zero-wait-state "
                         "memory), rounded up for wait states and lazy FP stacking")
    ap.add_argument("--dma-beats", type=float, default=64,
                    help="DMA bus accesses per set that can contend with the CPU on SRAM/AHB: AD7689 40 "
                         "(10 words in, 10 out, 20 CNV writes), ADXL375 14, downlink <= 9.2 bytes at 921,600 baud")
    ap.add_argument("--dma-stall", type=float, default=2, help="CPU stall cycles per contending DMA access (worst case)")
    ap.add_argument("--rates", nargs="+", type=int, default=[2000, 5000, 10000])
    ap.add_argument("--cpi", nargs="+", type=float, default=[1.0, 1.5])
    a = ap.parse_args()

    interrupts = 3 + a.tx_runs_per_set  # TIM3, SPI3 (deliver), DMA1_STREAM3, DMA2_STREAM7
    fixed_cycles = interrupts * a.irq_cycles + a.dma_beats * a.dma_stall
    feather_instr = a.chain_tick + a.cs_isr + a.tx_isr * a.tx_runs_per_set

    print(f"Feather-only instructions per set: {feather_instr:.0f} "
          f"(chains in the tick {a.chain_tick:.0f}, CS interrupt {a.cs_isr:.0f}, "
          f"downlink DMA {a.tx_isr * a.tx_runs_per_set:.1f}); "
          f"cycles besides instructions: {fixed_cycles:.0f} "
          f"({interrupts:.2f} interrupts x {a.irq_cycles:.0f}, {a.dma_beats:.0f} DMA beats x {a.dma_stall:.0f})")
    print()
    head = "| encoding | instructions per set (QEMU tick + main + Feather) | CPI | cycles per set |"
    head += "".join(f" idle at {r:,} sets/s |" for r in a.rates)
    print(head)
    print("|---|---|---|---|" + "---|" * len(a.rates))
    for name, (tick, main_loop) in (("Rice", a.rice), ("raw", a.raw)):
        instr = tick + main_loop + feather_instr
        for cpi in a.cpi:
            cycles = instr * cpi + fixed_cycles
            row = (f"| {name} | {tick:,.0f} + {main_loop:,.0f} + {feather_instr:,.0f} = {instr:,.0f} "
                   f"| {cpi:g} | {cycles:,.0f} |")
            for r in a.rates:
                idle = 1 - cycles * r / SYSCLK
                row += f" {idle * 100:.1f} % |"
            print(row)


main()
