<?xml version="1.0" encoding="UTF-8" ?>
<!-- The hydrostatic water column on an elastic plate of cases/hydrostatic_plate.xml, drawn the way
     a DualSPHysics user draws it, with default settings: boxes whose faces carry particles (the
     plate box z = 0 .. T holds T/dp + 1 particle layers, x = 0 .. L), tank-wall boxes touching the
     plate's ends, the water drawn first and the walls and the plate over it. Nothing in it is
     tuned for sphflex: with the default <flexstrucbody> settings (second-order gradient,
     <bodyshape value="drawn"/>) the plate is the box drawn, T thick and supported at the walls,
     x = 0 and x = L, though the plate box overlaps the walls there (docs/structures.md, "The
     drawn body"). across = T/dp. -->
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
                <newvar nwall="4" freeboard="0.1" ddt="2" substeps="0" tmax="0.5" />
            </predefinition>
            <definition dp="#T/across" units_comment="metres (m)">
                <pointref x="0" y="0" z="0" />
                <pointmin x="#-(nwall+2)*Dp" y="0" z="#-(nwall+2)*Dp" />
                <pointmax x="#L+(nwall+2)*Dp" y="0" z="#T+Hw+freeboard" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <!-- the water column, from the plate's top face to Hw above it, wall to wall -->
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-0.1" z="#T" />
                        <size x="#L" y="0.2" z="#Hw" />
                    </drawbox>
                    <!-- tank walls: boxes nwall dp thick touching x = 0 and x = L (the plate's clamps) -->
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#-nwall*Dp" y="-0.1" z="0" />
                        <size x="#nwall*Dp" y="0.2" z="#T+Hw+freeboard" />
                    </drawbox>
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#L" y="-0.1" z="0" />
                        <size x="#nwall*Dp" y="0.2" z="#T+Hw+freeboard" />
                    </drawbox>
                    <!-- the plate: span L, thickness T -->
                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-0.1" z="0" />
                        <size x="#L" y="0.2" z="#T" />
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
                    <point x="#L/2" y="0" z="#T/2" />
                </probe>
            </probes>
            <flexstrucs>
                <flexstrucbody mkbound="1" mkclamp="0">
                    <density value="#rhos" units_comment="kg/m^3" />
                    <youngmod value="#E" units_comment="Pa" />
                    <poissratio value="#nu" />
                    <constitmodel value="1" comment="1: plane strain" />
                    <hgfactor value="0.0" />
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
