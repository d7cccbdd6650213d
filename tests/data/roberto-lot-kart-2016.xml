<!--
  This model represents the dynamics of a go-kart
  Reference: https://eprints.soton.ac.uk/385883/
-->
<vehicle type="kart-6dof">
    <front-axle model="axle-car">
        <track units="m">1.055</track>
        <stiffness>
            <chassis>17.7e3</chassis>
            <antiroll>0.0</antiroll>
        </stiffness>
        <beta-steering>
            <left>-0.058</left>
            <right>0.058</right>
        </beta-steering>
    </front-axle> 

    <rear-axle model="axle-car">
        <track units="m">1.2</track>
        <stiffness>
            <chassis>60.0e3</chassis>
            <antiroll>0.0</antiroll>
        </stiffness>
        <inertia>0.2</inertia>
        <smooth_throttle_coeff> 0.01 </smooth_throttle_coeff>
        <brakes>
            <max_torque units="N.m">200.0</max_torque>
        </brakes>
        <engine>
            <maximum-power units="kW"> 20.1 </maximum-power>
        </engine>
    </rear-axle>

    <chassis model="chassis-car">
        <com>0.0 0.0 -0.25</com>
        <front_axle>0.645 0.0 0.111</front_axle>
        <rear_axle>-0.4 0.0 0.111</rear_axle>
        <mass>165.0</mass>
        <inertia>
            <Ixx> 20.0 </Ixx>  <Ixy> 0.0  </Ixy> <Ixz> 5.0  </Ixz>
            <Iyx> 0.0  </Iyx>  <Iyy> 15.0 </Iyy> <Iyz> 0.0  </Iyz>
            <Izx> 5.0  </Izx>  <Izy> 0.0  </Izy> <Izz> 25.0 </Izz>
        </inertia>
        <aerodynamics>
            <rho>1.2</rho>
            <cd> 0.7 </cd>
            <cl> 0.0 </cl>
            <area units="m2"> 1.0 </area>
        </aerodynamics>
    </chassis>

    <rear-tire model="tire-pacejka" type="normal">
        <radius>0.139</radius> 
        <radial-stiffness>61.3e3</radial-stiffness>
        <radial-damping>1.0e3</radial-damping>
        <nominal-vertical-load>560</nominal-vertical-load>
        <lambdaFz0>1.6</lambdaFz0>
        <Fz-max-ref2> 1.0 </Fz-max-ref2>
        <longitudinal>
            <pure>
                <pCx1>2.3</pCx1>
                <pDx1>0.9</pDx1>
                <pEx1>0.95</pEx1>
                <pKx1>20.0</pKx1>
                <pKx2>1.0</pKx2>
                <pKx3>-0.5</pKx3>
            </pure>
            <combined>
                <rBx1>14.0</rBx1>
                <rCx1>1.0</rCx1>    <!-- This one I am not 100% sure -->
            </combined>
        </longitudinal>
        <lateral>
            <pure>
                <pCy1>2.3</pCy1>
                <pDy1>1.5</pDy1>
                <pEy1>0.9</pEy1>
                <pKy1>37.6</pKy1> <!-- I have changed its sign -->
                <pKy2>1.6</pKy2>
                <pKy4>2.0</pKy4>
            </pure>
            <combined>
                <rBy1>12.0</rBy1>
                <rCy1>0.6</rCy1>
            </combined>
        </lateral>
    </rear-tire>

    <front-tire model="tire-pacejka" type="only lateral">
        <radius>0.139</radius> 
        <radial-stiffness>64.5e3</radial-stiffness>
        <radial-damping>1.0e3</radial-damping>
        <nominal-vertical-load>560</nominal-vertical-load>
        <lambdaFz0>1.6</lambdaFz0>
        <Fz-max-ref2> 1.0 </Fz-max-ref2>
        <longitudinal>
            <pure>
                <pCx1>0.0</pCx1>
                <pDx1>0.0</pDx1>
                <pEx1>0.0</pEx1>
                <pKx1>0.0</pKx1>
                <pKx2>0.0</pKx2>
                <pKx3>0.0</pKx3>
            </pure>
            <combined>
                <rBx1>0.0</rBx1>
                <rCx1>0.0</rCx1> 
            </combined>
        </longitudinal>
        <lateral>
            <pure>
                <pCy1>2.13</pCy1>
                <pDy1>1.5</pDy1>
                <pEy1>0.8</pEy1>
                <pKy1>34.1</pKy1> <!-- I have changed its sign -->
                <pKy2>1.6</pKy2>
                <pKy4>2.0</pKy4>
            </pure>
            <combined>
                <rBy1>0.0</rBy1>
                <rCy1>0.0</rCy1>
            </combined>
        </lateral>
    </front-tire>
</vehicle>
