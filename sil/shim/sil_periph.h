/* Points every peripheral instance macro of the device header at host memory (the
 * peripheral model owns the registers). Included at the end of
 * the stm32f4xx.h and stm32f4xx_hal.h wrappers. */
#ifndef SIL_PERIPH_H
#define SIL_PERIPH_H
#include <stdint.h>

#ifdef TIM1
extern TIM_TypeDef sil_periph_TIM1;
#undef TIM1
#define TIM1 (&sil_periph_TIM1)
#define SIL_HAS_TIM1 1
#endif
#ifdef TIM2
extern TIM_TypeDef sil_periph_TIM2;
#undef TIM2
#define TIM2 (&sil_periph_TIM2)
#define SIL_HAS_TIM2 1
#endif
#ifdef TIM3
extern TIM_TypeDef sil_periph_TIM3;
#undef TIM3
#define TIM3 (&sil_periph_TIM3)
#define SIL_HAS_TIM3 1
#endif
#ifdef TIM4
extern TIM_TypeDef sil_periph_TIM4;
#undef TIM4
#define TIM4 (&sil_periph_TIM4)
#define SIL_HAS_TIM4 1
#endif
#ifdef TIM5
extern TIM_TypeDef sil_periph_TIM5;
#undef TIM5
#define TIM5 (&sil_periph_TIM5)
#define SIL_HAS_TIM5 1
#endif
#ifdef TIM6
extern TIM_TypeDef sil_periph_TIM6;
#undef TIM6
#define TIM6 (&sil_periph_TIM6)
#define SIL_HAS_TIM6 1
#endif
#ifdef TIM7
extern TIM_TypeDef sil_periph_TIM7;
#undef TIM7
#define TIM7 (&sil_periph_TIM7)
#define SIL_HAS_TIM7 1
#endif
#ifdef TIM8
extern TIM_TypeDef sil_periph_TIM8;
#undef TIM8
#define TIM8 (&sil_periph_TIM8)
#define SIL_HAS_TIM8 1
#endif
#ifdef TIM9
extern TIM_TypeDef sil_periph_TIM9;
#undef TIM9
#define TIM9 (&sil_periph_TIM9)
#define SIL_HAS_TIM9 1
#endif
#ifdef TIM10
extern TIM_TypeDef sil_periph_TIM10;
#undef TIM10
#define TIM10 (&sil_periph_TIM10)
#define SIL_HAS_TIM10 1
#endif
#ifdef TIM11
extern TIM_TypeDef sil_periph_TIM11;
#undef TIM11
#define TIM11 (&sil_periph_TIM11)
#define SIL_HAS_TIM11 1
#endif
#ifdef TIM12
extern TIM_TypeDef sil_periph_TIM12;
#undef TIM12
#define TIM12 (&sil_periph_TIM12)
#define SIL_HAS_TIM12 1
#endif
#ifdef TIM13
extern TIM_TypeDef sil_periph_TIM13;
#undef TIM13
#define TIM13 (&sil_periph_TIM13)
#define SIL_HAS_TIM13 1
#endif
#ifdef TIM14
extern TIM_TypeDef sil_periph_TIM14;
#undef TIM14
#define TIM14 (&sil_periph_TIM14)
#define SIL_HAS_TIM14 1
#endif
#ifdef USART1
extern USART_TypeDef sil_periph_USART1;
#undef USART1
#define USART1 (&sil_periph_USART1)
#define SIL_HAS_USART1 1
#endif
#ifdef USART2
extern USART_TypeDef sil_periph_USART2;
#undef USART2
#define USART2 (&sil_periph_USART2)
#define SIL_HAS_USART2 1
#endif
#ifdef USART3
extern USART_TypeDef sil_periph_USART3;
#undef USART3
#define USART3 (&sil_periph_USART3)
#define SIL_HAS_USART3 1
#endif
#ifdef UART4
extern USART_TypeDef sil_periph_UART4;
#undef UART4
#define UART4 (&sil_periph_UART4)
#define SIL_HAS_UART4 1
#endif
#ifdef UART5
extern USART_TypeDef sil_periph_UART5;
#undef UART5
#define UART5 (&sil_periph_UART5)
#define SIL_HAS_UART5 1
#endif
#ifdef USART6
extern USART_TypeDef sil_periph_USART6;
#undef USART6
#define USART6 (&sil_periph_USART6)
#define SIL_HAS_USART6 1
#endif
#ifdef DMA1
extern DMA_TypeDef sil_periph_DMA1;
#undef DMA1
#define DMA1 (&sil_periph_DMA1)
#define SIL_HAS_DMA1 1
#endif
#ifdef DMA2
extern DMA_TypeDef sil_periph_DMA2;
#undef DMA2
#define DMA2 (&sil_periph_DMA2)
#define SIL_HAS_DMA2 1
#endif
#ifdef DMA1_Stream0
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream0;
#undef DMA1_Stream0
#define DMA1_Stream0 (&sil_periph_DMA1_Stream0)
#define SIL_HAS_DMA1_Stream0 1
#endif
#ifdef DMA1_Stream1
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream1;
#undef DMA1_Stream1
#define DMA1_Stream1 (&sil_periph_DMA1_Stream1)
#define SIL_HAS_DMA1_Stream1 1
#endif
#ifdef DMA1_Stream2
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream2;
#undef DMA1_Stream2
#define DMA1_Stream2 (&sil_periph_DMA1_Stream2)
#define SIL_HAS_DMA1_Stream2 1
#endif
#ifdef DMA1_Stream3
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream3;
#undef DMA1_Stream3
#define DMA1_Stream3 (&sil_periph_DMA1_Stream3)
#define SIL_HAS_DMA1_Stream3 1
#endif
#ifdef DMA1_Stream4
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream4;
#undef DMA1_Stream4
#define DMA1_Stream4 (&sil_periph_DMA1_Stream4)
#define SIL_HAS_DMA1_Stream4 1
#endif
#ifdef DMA1_Stream5
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream5;
#undef DMA1_Stream5
#define DMA1_Stream5 (&sil_periph_DMA1_Stream5)
#define SIL_HAS_DMA1_Stream5 1
#endif
#ifdef DMA1_Stream6
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream6;
#undef DMA1_Stream6
#define DMA1_Stream6 (&sil_periph_DMA1_Stream6)
#define SIL_HAS_DMA1_Stream6 1
#endif
#ifdef DMA1_Stream7
extern DMA_Stream_TypeDef sil_periph_DMA1_Stream7;
#undef DMA1_Stream7
#define DMA1_Stream7 (&sil_periph_DMA1_Stream7)
#define SIL_HAS_DMA1_Stream7 1
#endif
#ifdef DMA2_Stream0
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream0;
#undef DMA2_Stream0
#define DMA2_Stream0 (&sil_periph_DMA2_Stream0)
#define SIL_HAS_DMA2_Stream0 1
#endif
#ifdef DMA2_Stream1
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream1;
#undef DMA2_Stream1
#define DMA2_Stream1 (&sil_periph_DMA2_Stream1)
#define SIL_HAS_DMA2_Stream1 1
#endif
#ifdef DMA2_Stream2
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream2;
#undef DMA2_Stream2
#define DMA2_Stream2 (&sil_periph_DMA2_Stream2)
#define SIL_HAS_DMA2_Stream2 1
#endif
#ifdef DMA2_Stream3
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream3;
#undef DMA2_Stream3
#define DMA2_Stream3 (&sil_periph_DMA2_Stream3)
#define SIL_HAS_DMA2_Stream3 1
#endif
#ifdef DMA2_Stream4
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream4;
#undef DMA2_Stream4
#define DMA2_Stream4 (&sil_periph_DMA2_Stream4)
#define SIL_HAS_DMA2_Stream4 1
#endif
#ifdef DMA2_Stream5
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream5;
#undef DMA2_Stream5
#define DMA2_Stream5 (&sil_periph_DMA2_Stream5)
#define SIL_HAS_DMA2_Stream5 1
#endif
#ifdef DMA2_Stream6
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream6;
#undef DMA2_Stream6
#define DMA2_Stream6 (&sil_periph_DMA2_Stream6)
#define SIL_HAS_DMA2_Stream6 1
#endif
#ifdef DMA2_Stream7
extern DMA_Stream_TypeDef sil_periph_DMA2_Stream7;
#undef DMA2_Stream7
#define DMA2_Stream7 (&sil_periph_DMA2_Stream7)
#define SIL_HAS_DMA2_Stream7 1
#endif
#ifdef GPIOA
extern GPIO_TypeDef sil_periph_GPIOA;
#undef GPIOA
#define GPIOA (&sil_periph_GPIOA)
#define SIL_HAS_GPIOA 1
#endif
#ifdef GPIOB
extern GPIO_TypeDef sil_periph_GPIOB;
#undef GPIOB
#define GPIOB (&sil_periph_GPIOB)
#define SIL_HAS_GPIOB 1
#endif
#ifdef GPIOC
extern GPIO_TypeDef sil_periph_GPIOC;
#undef GPIOC
#define GPIOC (&sil_periph_GPIOC)
#define SIL_HAS_GPIOC 1
#endif
#ifdef GPIOD
extern GPIO_TypeDef sil_periph_GPIOD;
#undef GPIOD
#define GPIOD (&sil_periph_GPIOD)
#define SIL_HAS_GPIOD 1
#endif
#ifdef GPIOE
extern GPIO_TypeDef sil_periph_GPIOE;
#undef GPIOE
#define GPIOE (&sil_periph_GPIOE)
#define SIL_HAS_GPIOE 1
#endif
#ifdef GPIOF
extern GPIO_TypeDef sil_periph_GPIOF;
#undef GPIOF
#define GPIOF (&sil_periph_GPIOF)
#define SIL_HAS_GPIOF 1
#endif
#ifdef GPIOG
extern GPIO_TypeDef sil_periph_GPIOG;
#undef GPIOG
#define GPIOG (&sil_periph_GPIOG)
#define SIL_HAS_GPIOG 1
#endif
#ifdef GPIOH
extern GPIO_TypeDef sil_periph_GPIOH;
#undef GPIOH
#define GPIOH (&sil_periph_GPIOH)
#define SIL_HAS_GPIOH 1
#endif
#ifdef GPIOI
extern GPIO_TypeDef sil_periph_GPIOI;
#undef GPIOI
#define GPIOI (&sil_periph_GPIOI)
#define SIL_HAS_GPIOI 1
#endif
#ifdef RCC
extern RCC_TypeDef sil_periph_RCC;
#undef RCC
#define RCC (&sil_periph_RCC)
#define SIL_HAS_RCC 1
#endif
#ifdef PWR
extern PWR_TypeDef sil_periph_PWR;
#undef PWR
#define PWR (&sil_periph_PWR)
#define SIL_HAS_PWR 1
#endif
#ifdef FLASH
extern FLASH_TypeDef sil_periph_FLASH;
#undef FLASH
#define FLASH (&sil_periph_FLASH)
#define SIL_HAS_FLASH 1
#endif
#ifdef EXTI
extern EXTI_TypeDef sil_periph_EXTI;
#undef EXTI
#define EXTI (&sil_periph_EXTI)
#define SIL_HAS_EXTI 1
#endif
#ifdef SYSCFG
extern SYSCFG_TypeDef sil_periph_SYSCFG;
#undef SYSCFG
#define SYSCFG (&sil_periph_SYSCFG)
#define SIL_HAS_SYSCFG 1
#endif
#ifdef CRC
extern CRC_TypeDef sil_periph_CRC;
#undef CRC
#define CRC (&sil_periph_CRC)
#define SIL_HAS_CRC 1
#endif
#ifdef IWDG
extern IWDG_TypeDef sil_periph_IWDG;
#undef IWDG
#define IWDG (&sil_periph_IWDG)
#define SIL_HAS_IWDG 1
#endif
#ifdef WWDG
extern WWDG_TypeDef sil_periph_WWDG;
#undef WWDG
#define WWDG (&sil_periph_WWDG)
#define SIL_HAS_WWDG 1
#endif
#ifdef RTC
extern RTC_TypeDef sil_periph_RTC;
#undef RTC
#define RTC (&sil_periph_RTC)
#define SIL_HAS_RTC 1
#endif
#ifdef SPI1
extern SPI_TypeDef sil_periph_SPI1;
#undef SPI1
#define SPI1 (&sil_periph_SPI1)
#define SIL_HAS_SPI1 1
#endif
#ifdef SPI2
extern SPI_TypeDef sil_periph_SPI2;
#undef SPI2
#define SPI2 (&sil_periph_SPI2)
#define SIL_HAS_SPI2 1
#endif
#ifdef SPI3
extern SPI_TypeDef sil_periph_SPI3;
#undef SPI3
#define SPI3 (&sil_periph_SPI3)
#define SIL_HAS_SPI3 1
#endif
#ifdef I2C1
extern I2C_TypeDef sil_periph_I2C1;
#undef I2C1
#define I2C1 (&sil_periph_I2C1)
#define SIL_HAS_I2C1 1
#endif
#ifdef I2C2
extern I2C_TypeDef sil_periph_I2C2;
#undef I2C2
#define I2C2 (&sil_periph_I2C2)
#define SIL_HAS_I2C2 1
#endif
#ifdef I2C3
extern I2C_TypeDef sil_periph_I2C3;
#undef I2C3
#define I2C3 (&sil_periph_I2C3)
#define SIL_HAS_I2C3 1
#endif
#ifdef ADC1
extern ADC_TypeDef sil_periph_ADC1;
#undef ADC1
#define ADC1 (&sil_periph_ADC1)
#define SIL_HAS_ADC1 1
#endif
#ifdef ADC2
extern ADC_TypeDef sil_periph_ADC2;
#undef ADC2
#define ADC2 (&sil_periph_ADC2)
#define SIL_HAS_ADC2 1
#endif
#ifdef ADC3
extern ADC_TypeDef sil_periph_ADC3;
#undef ADC3
#define ADC3 (&sil_periph_ADC3)
#define SIL_HAS_ADC3 1
#endif
#ifdef ADC
extern ADC_Common_TypeDef sil_periph_ADC;
#undef ADC
#define ADC (&sil_periph_ADC)
#define SIL_HAS_ADC 1
#endif
#ifdef DAC
extern DAC_TypeDef sil_periph_DAC;
#undef DAC
#define DAC (&sil_periph_DAC)
#define SIL_HAS_DAC 1
#endif
#ifdef DBGMCU
extern DBGMCU_TypeDef sil_periph_DBGMCU;
#undef DBGMCU
#define DBGMCU (&sil_periph_DBGMCU)
#define SIL_HAS_DBGMCU 1
#endif
#endif
