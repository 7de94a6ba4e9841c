<?xml version="1.0" encoding="UTF-8" ?>
<!-- A 3-D cantilever of square section (L = 0.2 m (variable L), t = b = 0.02 m, L/t = 10) clamped at x = 0 by a
     block of boundary particles, under its own weight; constitmodel 3 (Saint Venant-Kirchhoff 3-D),
     free side faces. sphflex's own case (docs/structures.md, "3-D"):
     * `across` particles' spacings through the thickness (dp = t/across; the drawn body carries
       across + 1 layers with the volumes of the drawn section);
     * `zeta` times the critical velocity damping of the first bending mode (damping = 2 zeta omega_1,
       a sphflex extension): 1 settles the beam to its static deflection in about 0.1 s, 0 leaves it
       vibrating at its first bending frequency about the static value;
     * `E` Young's modulus (5e7 Pa: tip deflection 1.19 mm, 0.6 % of L; 2.5e5 Pa: large rotation).
     Timoshenko reference: sphflex.post.analytic.cantilever_tip_deflection and
     timoshenko_cantilever_frequencies (17.92 Hz at E = 5e7 Pa, nu = 0.3).
     CFL 0.2 (the structure alone: the static deflection within 0.03 % of CFL 0.1).
     sphflex run cases/cantilever3d.xml, with the options var across=8 or var zeta=0. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <hswl value="0" auto="false" />
            <gamma value="7" />
            <speedsystem value="5" auto="false" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <predefinition>
                <newvar across="4" zeta="1" E="5e7" L="0.2" />
                <newvar omega1="#2*pi()*17.9207*sqrt(E/5e7)*pow(0.2/L,2)" comment="first bending mode [rad/s] (Timoshenko at L = 0.2, nu = 0.3; scaled as Euler-Bernoulli)" />
            </predefinition>
            <definition dp="#0.02/across" units_comment="metres (m)">
                <pointmin x="-0.03" y="-0.02" z="#-0.05-L" />
                <pointmax x="#L+0.05" y="0.02" z="0.05" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.02" y="-0.01" z="0" />
                        <size x="0.02" y="0.02" z="0.02" />
                    </drawbox>
                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-0.01" z="0" />
                        <size x="#L" y="0.02" z="0.02" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1"><begin mov="1" start="0" /><mvnull id="1" /></objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <probes>
                <probe name="tip" dt="0.0002">
                    <point x="#L" y="0" z="0.01" />
                    <point x="#L-0.01" y="0" z="0.01" />
                </probe>
            </probes>
            <flexstrucs>
                <flexstrucbody mkbound="1" mkclamp="0">
                    <density value="1000" />
                    <youngmod value="#E" />
                    <poissratio value="0.3" />
                    <constitmodel value="3" />
                    <hgfactor value="0" />
                    <damping value="#2*zeta*omega1" />
                </flexstrucbody>
            </flexstrucs>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="Visco" value="0" />
            <parameter key="TimeMax" value="0.1" />
            <parameter key="TimeOut" value="0.01" />
        </parameters>
    </execution>
</case>
