<?xml version="1.0" encoding="UTF-8" ?>
<!-- Hydrostatic water column on an elastic plate (O'Connor & Rogers 2021, set-up as in
     ../docs/validation.md): a plate of span L and thickness T clamped at both ends into the tank
     walls, a water column of height Hw resting on it, the plate's own weight included.
     Euler-Bernoulli, clamped-clamped, plane strain: w_mid = -q L^4 / (384 D),
     D = E T^3 / (12 (1 - nu^2)), q = g (rhof Hw + rhos T).

     The lattice sits on multiples of dp and every particle of the plate stands for a dp x dp
     square across its thickness: its T/dp particle layers (z = 0 .. T-dp) fill exactly T (faces at
     -dp/2 and T-dp/2). Along the span, a particle clamp has no sharp face: the pairs between the
     last plate particles and the first clamp particles are elastic like any other (the clamp
     particles' own F and stress enter the sums), so the support acts at the clamp's first
     particle layer, not half a dp in front of it. The clamps' first layers therefore sit on the
     support lines x = 0 and x = L, with the plate's L/dp - 1 columns between them (measured on
     the plate alone against a plane-strain finite-element solution, docs/structures.md). The
     plate uses the second-order deformation gradient (the sphflex <gradient value="2"/>), with
     which a TLSPH plate bends as thick as the particles it is made of (docs/structures.md).
     DualSPHysics' own cases instead draw one more layer (particles on both faces) and rely on
     the first-order gradient's softer surfaces.
     All sizes are variables: sphflex run cases/hydrostatic_plate.xml with var options (T=0.05 ...);
     the resolution is the variable across=N (N particle layers across the plate: dp = T/N). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" units_comment="m/s^2" />
            <rhop0 value="1000" units_comment="kg/m^3" />
            <rhopgradient value="2" comment="hydrostatic initial density of the fluid" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="5" auto="false" />
            <coefsound value="10" />
            <speedsound value="50" auto="false" comment="Speed of sound (as TrixiParticles)" units_comment="m/s" />
            <coefh value="1.0" comment="h = coefh sqrt(2) dp in 2-D" />
            <cflnumber value="0.1" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <predefinition>
                <newvar L="1.0" T="0.05" Hw="2.0" across="10" E="67.5e9" nu="0.3" rhos="2700" />
                <newvar gradient="2" nwall="4" freeboard="0.1" ddt="2" substeps="0" tmax="0.5" />
            </predefinition>
            <definition dp="#T/across" units_comment="metres (m)">
                <pointref x="0" y="0" z="0" />
                <pointmin x="#-(nwall+2)*Dp" y="0" z="#-(nwall+2)*Dp" />
                <pointmax x="#L+(nwall+2)*Dp" y="0" z="#T+Hw+freeboard" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <!-- tank walls, nwall layers each; their lower part is the clamp of the plate, with its first
                         particle layer on the support lines x = 0 and x = L -->
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#-(nwall-1)*Dp" y="-0.1" z="0" />
                        <size x="#(nwall-1)*Dp" y="0.2" z="#T+Hw+freeboard" />
                    </drawbox>
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#L" y="-0.1" z="0" />
                        <size x="#(nwall-1)*Dp" y="0.2" z="#T+Hw+freeboard" />
                    </drawbox>
                    <!-- the plate: T/dp layers at z = 0 .. T-dp, L/dp - 1 columns at x = dp .. L-dp -->
                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#Dp" y="-0.1" z="0" />
                        <size x="#L-2*Dp" y="0.2" z="#T-Dp" />
                    </drawbox>
                    <!-- the water column: Hw/dp layers from z = T, between the walls -->
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#Dp" y="-0.1" z="#T" />
                        <size x="#L-2*Dp" y="0.2" z="#Hw-Dp" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1">
                <begin mov="1" start="0" />
                <mvnull id="1" />
            </objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <probes comment="sphflex extension: the plate particle at mid-span, mid-thickness">
                <probe name="mid" dt="0.001">
                    <point x="#L/2" y="0" z="#T/2-Dp/2" />
                </probe>
            </probes>
            <flexstrucs>
                <flexstrucbody mkbound="1" mkclamp="0">
                    <density value="#rhos" units_comment="kg/m^3" />
                    <youngmod value="#E" units_comment="Pa" />
                    <poissratio value="#nu" />
                    <constitmodel value="1" comment="1: plane strain" />
                    <hgfactor value="0.0" />
                    <gradient value="#gradient" comment="sphflex extension: 2 second-order deformation gradient, 1 as DualSPHysics" />
                    <bodyshape value="particles" comment="sphflex extension: every particle is a dp x dp cell of the plate (drawn as the particles' extent, not as the plate's faces)" />
                </flexstrucbody>
            </flexstrucs>
        </special>
        <parameters>
            <parameter key="SavePosDouble" value="1" />
            <parameter key="StepAlgorithm" value="2" comment="Symplectic" />
            <parameter key="Kernel" value="2" comment="Wendland" />
            <parameter key="ViscoTreatment" value="1" comment="artificial" />
            <parameter key="Visco" value="0.02" />
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="DensityDT" value="#ddt" comment="0: none, 2: Fourtakas" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="FlexStrucSubsteps" value="#substeps" comment="sphflex: 0 = as many structure sub-steps as it needs" />
            <parameter key="CoefDtMin" value="0.0001" />
            <parameter key="DtAllParticles" value="1" />
            <parameter key="TimeMax" value="#tmax" units_comment="seconds" />
            <parameter key="TimeOut" value="0.05" units_comment="seconds" />
            <simulationdomain>
                <posmin x="default - 5%" y="default" z="default - 20%" />
                <posmax x="default + 5%" y="default" z="default + 10%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
