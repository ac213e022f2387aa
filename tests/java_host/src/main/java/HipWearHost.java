import java.io.BufferedReader;
import java.io.File;
import java.io.FileReader;
import java.io.PrintWriter;
import java.util.ArrayList;
import java.util.List;

import no.ntnu.ihb.fmi4j.importer.fmi2.CoSimulationSlave;
import no.ntnu.ihb.fmi4j.importer.fmi2.Fmu;

/**
 * Runs HipWear.fmu with FMI4j, a Java FMI 2.0 importer.
 *
 * Usage: HipWearHost FMU INPUTS_CSV OUTPUTS_CSV [NAME=VALUE ...]
 *   INPUTS_CSV: header "dt,load_x,load_y,load_z,omega_x,omega_y,omega_z", one row per step (SI units).
 *   OUTPUTS_CSV: "time,cycles_completed,<every Real output>" after every step.
 *   NAME=VALUE: Real or String parameters set before initialization.
 * The JVM must preload libpython (LD_PRELOAD) and see numpy and scipy on PYTHONPATH.
 */
public final class HipWearHost {
    private static final String[] INPUTS = {"load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z"};

    public static void main(String[] args) throws Exception {
        Fmu fmu = Fmu.from(new File(args[0]));
        CoSimulationSlave slave = fmu.asCoSimulationFmu().newInstance("java");
        var vars = slave.getModelVariables();
        slave.setupExperiment(0.0, 0.0, 0.0);
        slave.enterInitializationMode();
        for (int i = 3; i < args.length; i++) {
            String[] kv = args[i].split("=", 2);
            long vr = vars.getByName(kv[0]).getValueReference();
            boolean isString = vars.getStrings().stream().anyMatch(v -> v.getName().equals(kv[0]));
            if (isString) {
                slave.writeString(new long[]{vr}, new String[]{kv[1]});
            } else {
                slave.writeReal(new long[]{vr}, new double[]{Double.parseDouble(kv[1])});
            }
        }
        slave.exitInitializationMode();

        long[] in = new long[INPUTS.length];
        for (int i = 0; i < INPUTS.length; i++) in[i] = vars.getByName(INPUTS[i]).getValueReference();
        List<String> outNames = new ArrayList<>();
        List<Long> outRefs = new ArrayList<>();
        vars.getReals().forEach(v -> {
            if ("output".equals(v.getCausality().name().toLowerCase())) {
                outNames.add(v.getName());
                outRefs.add(v.getValueReference());
            }
        });
        long[] out = outRefs.stream().mapToLong(Long::longValue).toArray();
        long cyc = vars.getByName("cycles_completed").getValueReference();

        try (BufferedReader r = new BufferedReader(new FileReader(args[1]));
             PrintWriter w = new PrintWriter(args[2])) {
            w.println("time,cycles_completed," + String.join(",", outNames));
            r.readLine();
            double t = 0.0;
            String line;
            double[] values = new double[out.length];
            int[] cycles = new int[1];
            while ((line = r.readLine()) != null) {
                String[] cells = line.split(",");
                double dt = Double.parseDouble(cells[0]);
                double[] u = new double[INPUTS.length];
                for (int i = 0; i < u.length; i++) u[i] = Double.parseDouble(cells[i + 1]);
                slave.writeReal(in, u);
                if (!slave.doStep(t, dt)) {
                    System.err.println("doStep refused at t = " + t + ": " + slave.getLastStatus());
                    System.exit(3);
                }
                t += dt;
                slave.readReal(out, values);
                slave.readInteger(new long[]{cyc}, cycles);
                StringBuilder sb = new StringBuilder();
                sb.append(Double.toString(t)).append(',').append(cycles[0]);
                for (double v : values) sb.append(',').append(Double.toString(v));
                w.println(sb);
            }
        }
        if (!slave.terminate()) {
            System.err.println("fmi2Terminate failed: " + slave.getLastStatus());
            System.exit(4);
        }
        // a normal exit: hipwear's FMU runtime never finalises the interpreter it embeds, so
        // nothing of Python's teardown runs while the JVM exits
        slave.close();
        fmu.close();
        System.exit(0);
    }
}
