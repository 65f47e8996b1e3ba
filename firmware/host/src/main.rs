//! `exo-pil-host`: the host side of the processor-in-the-loop run (scripts/pil drives it).
//!
//! - `trace JSONL TRACE`: the trace file (`exo_pil::record`) from run.mcap's `/sensors/raw`
//!   messages, one JSON message a line.
//! - `run IMAGE TRACE TORQUES`: the replay on the host, the same `exo_pil::replay` the firmware
//!   runs, built without exo-control's std.
//! - `compare --trace T --host H --qemu Q --measures M --elf ELF --out result.json
//!   [--tolerance 1e-9] [--sim JSONL] [--run KEY=VALUE]...`: every tick's torques of QEMU
//!   against the host's, with the firmware's measurements and its ELF's footprint, into
//!   result.json; exits 1 when the torques differ beyond the tolerance, a tick failed or is
//!   missing. `--sim`: the run's own commands (run.mcap's `/joint_states`, one message a line),
//!   compared with the host's for information.
//! - `perturb TORQUES OUT TICK RELATIVE`: a copy of a torque file with the tick's largest
//!   torque changed by RELATIVE (of max(1 N m, |u|)): scripts/pil checks `compare` refuses it.

mod elf;
mod trace;

use std::path::Path;
use std::process::ExitCode;

use exo_pil::compare::{compare, Comparison};
use exo_pil::record::{self, Measures, TickInput, TickOutput, MEASURES_MAGIC, TORQUE_MAGIC, TRACE_MAGIC};
use exo_pil::replay::{phase_name, Replay};
use serde_json::{json, Map, Value};

/// The torques' tolerance, relative (absolute below 1 N m).
const TOLERANCE: f64 = 1e-9;
/// The budgets of DESIGN.md ("Budgets"): worst tick, instructions; RAM and flash, bytes.
const WORST_TICK_INSTRUCTIONS: u64 = 400_000;
const RAM_BYTES: u64 = 256 * 1024;
const FLASH_BYTES: u64 = 1024 * 1024;

type Result<T> = std::result::Result<T, String>;

fn read(path: &str) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| format!("{path}: {e}"))
}

fn write(path: &str, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| format!("{path}: {e}"))
}

/// The ticks of a trace file.
fn read_trace(path: &str) -> Result<Vec<TickInput>> {
    let bytes = read(path)?;
    let (count, recs) = record::records(&bytes, TRACE_MAGIC, TickInput::BYTES).map_err(|e| format!("{path}: {e}"))?;
    let ticks: Vec<_> = recs.map(|r| TickInput::decode(r.try_into().expect("record size"))).collect();
    if ticks.len() != count as usize {
        return Err(format!("{path}: {} ticks, its header announces {count}", ticks.len()));
    }
    Ok(ticks)
}

/// The ticks of a torque file and the count its header announced.
fn read_torques(path: &str) -> Result<(u32, Vec<TickOutput>)> {
    let bytes = read(path)?;
    let (count, recs) = record::records(&bytes, TORQUE_MAGIC, TickOutput::BYTES).map_err(|e| format!("{path}: {e}"))?;
    Ok((count, recs.map(|r| TickOutput::decode(r.try_into().expect("record size"))).collect()))
}

fn write_records<const N: usize>(
    path: &str,
    magic: [u8; 8],
    records: impl ExactSizeIterator<Item = [u8; N]>,
) -> Result<()> {
    let count = u32::try_from(records.len()).map_err(|_| format!("{path}: too many records"))?;
    let mut bytes = record::header(magic, count, N).to_vec();
    records.for_each(|r| bytes.extend_from_slice(&r));
    write(path, &bytes)
}

fn cmd_trace(jsonl: &str, out: &str) -> Result<()> {
    let text = String::from_utf8(read(jsonl)?).map_err(|e| format!("{jsonl}: {e}"))?;
    let ticks = trace::from_json_lines(&text).map_err(|e| format!("{jsonl}: {e}"))?;
    if ticks.is_empty() {
        return Err(format!("{jsonl}: no raw sensor frames"));
    }
    write_records(out, TRACE_MAGIC, ticks.iter().map(TickInput::encode))?;
    println!("exo-pil-host: {} ticks written to {out}", ticks.len());
    Ok(())
}

fn cmd_run(image: &str, trace: &str, out: &str) -> Result<()> {
    let image_bytes = read(image)?;
    // The image's section table is read in place and wants 8-byte alignment: copy it into u64s.
    let mut words = vec![0u64; image_bytes.len().div_ceil(8)];
    let aligned: &mut [u8] = bytemuck_bytes(&mut words);
    aligned[..image_bytes.len()].copy_from_slice(&image_bytes);
    let mut replay = Replay::from_image(&aligned[..image_bytes.len()]).map_err(|e| format!("{image}: {e}"))?;
    let ticks = read_trace(trace)?;
    let outs: Vec<_> = ticks.iter().map(|t| replay.tick(t).encode()).collect();
    write_records(out, TORQUE_MAGIC, outs.into_iter())?;
    println!("exo-pil-host: {} ticks run on the host, torques in {out}", ticks.len());
    Ok(())
}

/// `words` as bytes.
fn bytemuck_bytes(words: &mut [u64]) -> &mut [u8] {
    // SAFETY: u8 has no alignment or validity requirement; the length covers the same memory.
    unsafe { std::slice::from_raw_parts_mut(words.as_mut_ptr().cast(), words.len() * 8) }
}

/// The value of `--flag` among `args`.
fn flag<'a>(args: &'a [String], name: &str) -> Result<&'a str> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map(String::as_str)
        .ok_or(format!("{name} missing"))
}

fn percentile(sorted: &[u64], p: f64) -> u64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn cmd_compare(args: &[String]) -> Result<bool> {
    let trace = read_trace(flag(args, "--trace")?)?;
    let (_, host) = read_torques(flag(args, "--host")?)?;
    let (announced, qemu) = read_torques(flag(args, "--qemu")?)?;
    let measures_path = flag(args, "--measures")?;
    let m_bytes = read(measures_path)?;
    let (_, mut recs) =
        record::records(&m_bytes, MEASURES_MAGIC, Measures::BYTES).map_err(|e| format!("{measures_path}: {e}"))?;
    let m = recs.next().map(|r| Measures::decode(r.try_into().expect("record size")));
    let m = m.ok_or(format!("{measures_path}: no measurements"))?;
    let elf_path = flag(args, "--elf")?;
    let fp = elf::footprint(&read(elf_path)?).ok_or(format!("{elf_path}: not a 32-bit little-endian ELF"))?;
    let tolerance = match flag(args, "--tolerance") {
        Ok(t) => t.parse::<f64>().map_err(|e| format!("--tolerance {t}: {e}"))?,
        Err(_) => TOLERANCE,
    };
    let out = flag(args, "--out")?;

    let c: Comparison = compare(&host, &qemu);
    let simulator = match flag(args, "--sim") {
        Ok(path) => {
            let text = String::from_utf8(read(path)?).map_err(|e| format!("{path}: {e}"))?;
            let sim = trace::efforts_from_json_lines(&text).map_err(|e| format!("{path}: {e}"))?;
            let as_ticks: Vec<_> = host.iter().zip(&sim).map(|(h, u)| TickOutput { u: *u, ..*h }).collect();
            let s = compare(&host, &as_ticks);
            json!({
                "ticks": s.ticks,
                "max_rel_torque_error": s.max_rel_torque_error,
                "worst": {"tick": s.worst.0, "joint": s.worst.1},
                "identical_ticks": s.identical_ticks,
                "note": "the run's own commands (run.mcap /joint_states effort) against this replay's on the host: the simulator's controller is exo-control's std build (the platform's sin_cos; libm here) and, without sensor faults, gets the plant's base state where this replay estimates it from the raw frame (BaseEstimator)",
            })
        }
        Err(_) => Value::Null,
    };
    let missing_trace = trace.len().abs_diff(host.len()) + trace.len().abs_diff(announced as usize);
    let passed = c.passes(tolerance) && missing_trace == 0;
    let mut instructions: Vec<u64> = qemu.iter().map(|o| u64::from(o.instructions)).collect();
    instructions.sort_unstable();
    let (median, max, p99) = if instructions.is_empty() {
        (0, 0, 0)
    } else {
        (percentile(&instructions, 0.5), *instructions.last().unwrap_or(&0), percentile(&instructions, 0.99))
    };
    let worst_tick = qemu.iter().position(|o| u64::from(o.instructions) == max).unwrap_or(0);
    let ram_bytes = fp.static_ram_bytes + m.stack_high_water_bytes;
    let hardware_f64 = !fp.soft_float.iter().any(|f| elf::SOFT_ARITHMETIC.contains(&f.as_str()));
    let ram_needed = fp.static_ram_bytes - m.heap_arena_bytes + m.heap_high_water_bytes + m.stack_high_water_bytes;
    let (wt, wj) = c.worst;
    let sections: Map<String, Value> = fp
        .sections
        .iter()
        .map(|(name, addr, size, w)| {
            (name.clone(), json!({"address": format!("{addr:#010x}"), "bytes": size, "ram": w}))
        })
        .collect();
    let mut run = Map::new();
    for kv in args.windows(2).filter(|w| w[0] == "--run").map(|w| &w[1]) {
        let (k, v) = kv.split_once('=').ok_or(format!("--run {kv}: not KEY=VALUE"))?;
        run.insert(k.to_string(), v.parse::<Value>().unwrap_or_else(|_| Value::String(v.to_string())));
    }
    let result = json!({
        "ticks": c.ticks,
        "max_rel_torque_error": c.max_rel_torque_error,
        "tolerance": tolerance,
        "passed": passed,
        "worst_torque": {
            "tick": wt, "joint": wj,
            "t": trace.get(wt).map(|t| t.t),
            "host_u": host.get(wt).map(|o| o.u[wj]),
            "qemu_u": qemu.get(wt).map(|o| o.u[wj]),
        },
        "identical_ticks": c.identical_ticks,
        "missing_ticks": c.missing + missing_trace,
        "status_mismatches": c.status_mismatches,
        "step_errors": c.step_errors,
        "instructions_per_tick": {
            "median": median, "max": max, "p99": p99,
            "mean": instructions.iter().sum::<u64>() / (instructions.len().max(1) as u64),
            "worst_tick": worst_tick,
            "worst_tick_t": trace.get(worst_tick).map(|t| t.t),
            "worst_tick_phase": qemu.get(worst_tick).map(|o| phase_name(o.phase)),
            "resolution": m.instructions_per_count,
            "counted": "instructions, not cycles: QEMU -icount shift=0 advances its virtual clock 1 ns an instruction; the board's CMSDK APB timer 0 counts at 25 MHz, one count per `resolution` instructions (calibrated at boot)",
        },
        "init_instructions": m.init_instructions,
        "timer_calibration": {
            "instructions": m.calibration_instructions, "counts": m.calibration_counts,
            "instructions_per_count": m.calibration_instructions as f64 / m.calibration_counts.max(1) as f64,
        },
        "ram_bytes": ram_bytes,
        "ram": {
            "static_bytes": fp.static_ram_bytes,
            "heap_arena_bytes": m.heap_arena_bytes,
            "heap_high_water_bytes": m.heap_high_water_bytes,
            "heap_peak_bytes": m.heap_peak_bytes,
            "stack_high_water_bytes": m.stack_high_water_bytes,
            "stack_construction_high_water_bytes": m.stack_init_high_water_bytes,
            "stack_tick_high_water_bytes": m.stack_tick_high_water_bytes,
            "stack_region_bytes": m.stack_region_bytes,
            "needed_bytes": ram_needed,
            "note": "ram_bytes = static (.data + .bss + .uninit, the heap arena included) + the stack's high-water mark (painted); needed_bytes puts the heap's high-water mark in place of the arena",
        },
        "flash_bytes": fp.flash_bytes,
        "sections": sections,
        "tick_allocations": m.tick_allocations,
        "soft_float_routines": fp.soft_float,
        "targets": {
            "torques_within_tolerance": c.max_rel_torque_error <= tolerance,
            "worst_tick_le_400k_instructions": max <= WORST_TICK_INSTRUCTIONS,
            "ram_le_256_kib": ram_bytes <= RAM_BYTES,
            "flash_le_1_mib": fp.flash_bytes <= FLASH_BYTES,
        },
        "hardware_f64_arithmetic": hardware_f64,
        "simulator": simulator,
        "run": run,
    });
    if let Some(dir) = Path::new(out).parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let text = serde_json::to_string_pretty(&result).map_err(|e| e.to_string())?;
    write(out, format!("{text}\n").as_bytes())?;

    let verdict = |ok: bool| if ok { "ok" } else { "MISS" };
    println!(
        "PIL: {} ticks; torques: max |du|/max(1 N m,|u|) {:.3e} (tolerance {tolerance:.0e}; {} ticks bit for bit), {} status mismatches, {} step errors, {} missing",
        c.ticks,
        c.max_rel_torque_error,
        c.identical_ticks,
        c.status_mismatches,
        c.step_errors,
        c.missing + missing_trace
    );
    println!(
        "PIL: instructions a tick (QEMU, not cycles): median {median}, max {max} (tick {worst_tick}) [{} <= 400k]; construction {}",
        verdict(max <= WORST_TICK_INSTRUCTIONS),
        m.init_instructions
    );
    println!(
        "PIL: RAM {ram_bytes} bytes = static {} (heap arena {}) + stack {} [{} <= 256 KiB]; heap high-water {}, so {ram_needed} needed",
        fp.static_ram_bytes,
        m.heap_arena_bytes,
        m.stack_high_water_bytes,
        verdict(ram_bytes <= RAM_BYTES),
        m.heap_high_water_bytes
    );
    println!(
        "PIL: flash {} bytes [{} <= 1 MiB]; {} allocations in the ticks; soft-float routines linked: {:?}",
        fp.flash_bytes,
        verdict(fp.flash_bytes <= FLASH_BYTES),
        m.tick_allocations,
        fp.soft_float
    );
    if !hardware_f64 {
        println!("PIL: WARNING: f64 arithmetic is in software (built without -C target-cpu=cortex-m7?): the instruction counts are not the M7's");
    }
    if let Some(e) = simulator.get("max_rel_torque_error").and_then(Value::as_f64) {
        println!("PIL: the host replay against the simulator's own commands: max {e:.3e} (not bit for bit: std sin_cos and the true base state there)");
    }
    if !passed {
        eprintln!("PIL: FAILED: QEMU's torques are not the host's (or a tick failed); {out}");
    }
    Ok(passed)
}

/// A copy of a torque file with one torque changed by a relative `rel`: what `compare` must
/// refuse (scripts/pil checks that it does).
fn cmd_perturb(input: &str, out: &str, tick: &str, rel: &str) -> Result<()> {
    let (_, mut ticks) = read_torques(input)?;
    let tick: usize = tick.parse().map_err(|e| format!("tick {tick}: {e}"))?;
    let rel: f64 = rel.parse().map_err(|e| format!("relative {rel}: {e}"))?;
    let n = ticks.len();
    let o = ticks.get_mut(tick).ok_or(format!("{input}: no tick {tick} of {n}"))?;
    // The largest torque of the tick, so the change is `rel` of it whatever the floor.
    let j = (0..o.u.len()).max_by(|&a, &b| o.u[a].abs().total_cmp(&o.u[b].abs())).unwrap_or(0);
    o.u[j] += rel * o.u[j].abs().max(exo_pil::compare::TORQUE_FLOOR_NM);
    write_records(out, TORQUE_MAGIC, ticks.iter().map(TickOutput::encode))?;
    println!("exo-pil-host: tick {tick}, joint {j} changed by {rel:e} relative, in {out}");
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("trace") if args.len() == 3 => cmd_trace(&args[1], &args[2]).map(|()| true),
        Some("run") if args.len() == 4 => cmd_run(&args[1], &args[2], &args[3]).map(|()| true),
        Some("compare") => cmd_compare(&args[1..]),
        Some("perturb") if args.len() == 5 => cmd_perturb(&args[1], &args[2], &args[3], &args[4]).map(|()| true),
        _ => Err("usage: exo-pil-host trace JSONL TRACE | run IMAGE TRACE TORQUES | compare --trace T --host H --qemu Q --measures M --elf ELF --out JSON [--tolerance X] [--run K=V]... | perturb TORQUES OUT TICK RELATIVE".to_string()),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("exo-pil-host: {e}");
            ExitCode::from(2)
        }
    }
}
